"""Python and the command line give identical numbers (bitwise, through the CLI's CSV output)."""

import numpy as np

import grancasimir as gc
from conftest import assert_bitwise, read_csv


def test_force_field_equals_field_csv(cli, tmp_path):
    prefix = tmp_path / "square"
    cli("field", "data/configs/square.toml", "--phi", "0.24", "--grid", "14x11", "--seeds", "3",
        "--out", prefix)
    square = gc.Configuration.from_toml("data/configs/square.toml")
    f = gc.force_field(square, 0.24, grid=(14, 11), seeds=3)
    assert len(f["trajectories"]) > 0
    grid = read_csv(f"{prefix}/field-grid.csv")
    xx, yy = np.meshgrid(f["x"], f["y"])  # the CSV runs over x fastest, rows of y
    assert_bitwise(grid["x"], xx, "x")
    assert_bitwise(grid["y"], yy, "y")
    assert_bitwise(grid["f_x"], f["f_x"], "f_x")
    assert_bitwise(grid["f_y"], f["f_y"], "f_y")
    assert_bitwise(grid["attraction"], f["attraction"], "attraction")
    assert np.isnan(grid["f_x"]).sum() == f["excluded"].sum() > 0
    equilibria = read_csv(f"{prefix}/field-equilibria.csv")
    assert list(equilibria["kind"]) == [e["kind"] for e in f["equilibria"]]
    assert_bitwise(equilibria["x"], [e["x"] for e in f["equilibria"]], "equilibria x")
    assert_bitwise(equilibria["y"], [e["y"] for e in f["equilibria"]], "equilibria y")
    assert_bitwise(equilibria["eig1_re"], [e["eigenvalues"][0, 0] for e in f["equilibria"]], "eig1_re")
    points = read_csv(f"{prefix}/field-points.csv")
    assert points["name"] == [p["name"] for p in f["points"]]
    assert_bitwise(points["f_abs"], [p["f_abs"] for p in f["points"]], "point |F|")
    trajectories = read_csv(f"{prefix}/field-trajectories.csv")
    ours = np.concatenate([t["points"] for t in f["trajectories"]])
    assert_bitwise(trajectories["x"], ours[:, 0], "trajectory x")
    assert_bitwise(trajectories["y"], ours[:, 1], "trajectory y")
    stops = [t["stop"] for t in f["trajectories"] for _ in t["points"]]
    assert trajectories["stop"] == stops


def test_force_field_under_another_rule_and_window(cli, tmp_path):
    prefix = tmp_path / "axis"
    cli("field", "--phi", "0.54", "--geometry", "axis", "--grid", "9x8", "--range", "20,180,25,175",
        "--trajectories", "none", "--out", prefix)
    f = gc.force_field(None, 0.54, geometry="axis", grid=(9, 8), window=(20, 180, 25, 175), trajectories="none")
    grid = read_csv(f"{prefix}/field-grid.csv")
    assert_bitwise(grid["f_x"], f["f_x"], "f_x")
    assert_bitwise(grid["f_y"], f["f_y"], "f_y")
    assert f["window"] == (20.0, 180.0, 25.0, 175.0)


def test_phase_slice_equals_phase_csv(cli, tmp_path):
    prefix = tmp_path / "phase"
    cli("phase", "--grid", "7x4", "--others", "40", "--out", prefix)
    s = gc.phase_slice("phi-alpha", grid=(7, 4), others=[40])
    grid = read_csv(f"{prefix}/phase-grid.csv")
    xx, yy = np.meshgrid(s["x"], s["y"])
    assert_bitwise(grid["phi"], xx, "phi")
    assert_bitwise(grid["alpha"], yy, "alpha")
    assert_bitwise(grid["f"], s["f"], "F_AB")
    assert s["f"].shape == (len(s["y"]), 7) and len(s["y"]) == 4 + 5  # the default rows are inserted
    interface = read_csv(f"{prefix}/phase-interface.csv")
    ours = [s["interface"]] + [i for _, i in s["others"]]
    for key in ("phi", "d", "alpha", "branch"):
        assert_bitwise(interface[key], np.concatenate([i[key] for i in ours]), f"interface {key}")
    assert len(s["interface"]["phi"]) > 0 and s["others"][0][0] == 40.0


def test_phase_slice_phi_d_plane_with_model_switches(cli, tmp_path):
    prefix = tmp_path / "phid"
    cli("phase", "--plane", "phi-d", "--fixed", "alpha=0.7", "--grid", "5x4", "--rows", "30",
        "--phi-range", "0.4,0.65", "--d-range", "26,60", "--others", "--model", "small-k",
        "--geometry", "axis", "--quadrature", "standard", "--out", prefix)
    s = gc.phase_slice("phi-d", 0.7, grid=(5, 4), rows=[30], phi_range=(0.4, 0.65), d_range=(26, 60),
                       others=[], model=gc.Model(model="small-k"), geometry="axis", quadrature="standard")
    grid = read_csv(f"{prefix}/phase-grid.csv")
    assert_bitwise(grid["f"], s["f"], "F_AB")
    interface = read_csv(f"{prefix}/phase-interface.csv")
    assert_bitwise(interface["phi"], s["interface"]["phi"], "phi_c")
    assert s["model"].model == "small-k" and s["model"].geometry == "axis"


def test_forces_and_structure_equal_their_csv(cli, tmp_path):
    out = tmp_path / "triple"
    cli("force", "data/configs/triple-x.toml", "--phi", "0.3", "--geometry", "frames", "--out", out)
    triple = gc.Configuration.from_toml("data/configs/triple-x.toml")
    result = gc.forces(triple, 0.3, geometry="frames")
    table = read_csv(out / "forces.csv")
    assert table["intruder"] == result.names
    assert_bitwise(table["f_x"], result.forces[:, 0], "f_x")
    assert_bitwise(table["f_y"], result.forces[:, 1], "f_y")
    assert_bitwise(table["angle_deg"], result.angles_deg, "angle")
    out = tmp_path / "structure"
    ks = [0.01, 0.1, 1.0, 3.0]
    cli("structure", "--phi", "0.24", "--alpha", "0.7", "--k", ",".join(map(str, ks)), "--out", out)
    s = gc.structure(0.24, 0.7, ks)
    table = read_csv(out / "structure.csv")
    for key in ("k", "s_nn", "s_nt", "s_tt", "s_par", "s_perp", "g", "g_ex"):
        assert_bitwise(table[key], s[key], key)
