"""grancasimir: fluctuation-induced (Casimir-like) forces between intruders in a randomly driven granular fluid.

The theory of Shaebani, Sarabadani & Wolf, PRL 108, 198001 (2012) (SSW12), extended to any configuration of
intruders, and an event-driven MD engine to check it: the Rust library ``grancasimir``, from Python. Every number
is computed, and every input checked, by the library; errors are ``ValueError`` (``OSError`` for files) with the
message of the command line.

Units (reduced): small-disk radius r = 1, mass m = 1, temperatures in units of the mean-field steady temperature
T_0; lengths in r, forces in T_0/r, 2D pressures in T_0/r^2, wavenumbers in 1/r, MD time in r sqrt(m/T_0).

Sign conventions: a Cartesian force component is the force ON an intruder along +x or +y; SSW12's scalar pair
force F_AB = -(f_A . e_AB), e_AB the unit vector from A to B, is > 0 for repulsion and < 0 for attraction.

>>> import grancasimir as gc
>>> pair = gc.Configuration.reference_pair()            # L = 200, R = 10, D_AB = 30
>>> round(gc.pair_force(pair, 0.66, 0.8, geometry="axis"), 4)   # the paper's rule
-0.0385
"""

from ._grancasimir import (
    BUILD_COMMIT,
    CONVENTIONS,
    Configuration,
    Forces,
    Model,
    PressureTable,
    Simulation,
    StatePoint,
    __version__,
    force_field,
    forces,
    nonadditivity,
    pair_force,
    phase_slice,
    sign_change_packing_fraction,
    state,
    structure,
)

__all__ = [
    "BUILD_COMMIT",
    "CONVENTIONS",
    "Configuration",
    "Forces",
    "Model",
    "PressureTable",
    "Simulation",
    "StatePoint",
    "__version__",
    "force_field",
    "forces",
    "nonadditivity",
    "pair_force",
    "phase_slice",
    "sign_change_packing_fraction",
    "state",
    "structure",
]
