"""grancasimir from Python in a few lines: F_AB(phi) of the reference pair for three D_AB, a phi-alpha slice of the
sign of F_AB, and a short MD run. Run from the repository root: `python python/examples/quickstart.py`; with
matplotlib installed it also draws quickstart.png.

Units: lengths in the small-disk radius r, forces in T_0/r; F_AB > 0 is repulsion (SSW12's convention).
"""

import numpy as np

import grancasimir as gc

# 1. F_AB(phi) at alpha = 0.8 for three centre distances, under the paper's `axis` rule (SSW12 Fig. 1b).
phis = np.linspace(0.1, 0.68, 30)
curves = {}
for d in (30, 40, 50):
    pair = gc.Configuration.reference_pair(box_side=200, radius=10, distance=d)
    curves[d] = [gc.pair_force(pair, phi, 0.8, geometry="axis") for phi in phis]
    print(f"D_AB = {d}: F_AB(0.66) = {gc.pair_force(pair, 0.66, 0.8, geometry='axis'):+.4f} T_0/r")

# 2. The phi-alpha slice at D_AB = 30 (SSW12 Fig. 4c) and its interface F_AB = 0.
phase = gc.phase_slice("phi-alpha", 30, grid=(30, 24), others=[], geometry="axis")
print("interface phi_c at alpha = 0.8:", phase["interface"]["phi"][phase["interface"]["alpha"] == 0.8])

# 3. A short MD run of a small box with two intruders: per-interval forces as numpy arrays.
box = gc.Configuration(40, [(12, 20, 4), (28, 20, 4)])
sim = gc.Simulation(box, phi=0.4, alpha=0.8, tau=10, warmup=20, samples=1, seed=1)
records = sim.run_intervals(20)
f_a = records["force"][:, 0, 0]  # F_x on A, one value per interval
print(f"MD: N = {sim.disk_count}, F_x on A = {f_a.mean():+.3f} +- {f_a.std(ddof=1) / np.sqrt(len(f_a)):.3f} T_0/r")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None
if plt is not None:
    fig, (left, middle, right) = plt.subplots(1, 3, figsize=(15, 4.2))
    for d, f in curves.items():
        left.plot(phis, f, label=f"D_AB = {d}")
    left.axhline(0, color="grey", lw=0.5)
    left.set(xlabel="phi", ylabel="F_AB (T_0/r)", title="reference pair, alpha = 0.8 (axis rule)")
    left.legend()
    limit = np.percentile(np.abs(phase["f"]), 98)
    mesh = middle.pcolormesh(phase["x"], phase["y"], phase["f"], cmap="RdBu", vmin=-limit, vmax=limit)
    middle.plot(phase["interface"]["phi"], phase["interface"]["alpha"], "k.-", label="F_AB = 0")
    middle.set(xlabel="phi", ylabel="alpha", title="phi-alpha slice, D_AB = 30 (blue: repulsion)")
    middle.legend()
    fig.colorbar(mesh, ax=middle, label="F_AB (T_0/r)")
    right.plot(records["index"], records["force"][:, 0, 0], ".-", label="F_x on A")
    right.plot(records["index"], records["force"][:, 1, 0], ".-", label="F_x on B")
    right.set(xlabel="interval", ylabel="force (T_0/r)", title=f"MD, N = {sim.disk_count}, phi = 0.4")
    right.legend()
    fig.tight_layout()
    fig.savefig("quickstart.png", dpi=100)
    print("wrote quickstart.png")
