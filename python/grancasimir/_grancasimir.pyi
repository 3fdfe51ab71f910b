"""Type stubs of the extension module grancasimir._grancasimir (the Rust library through pyo3).

Units: lengths in the small-disk radius r, temperatures in T_0, forces in T_0/r, 2D pressures in T_0/r^2,
wavenumbers in 1/r, MD time in r sqrt(m/T_0). A Cartesian force is the force ON an intruder along +x/+y; SSW12's
pair force F_AB = -(f_A . e_AB) is > 0 for repulsion. Errors: ValueError (OSError for files) with the message of
the command line.
"""

from os import PathLike
from pathlib import Path
from typing import Any, Literal, Optional, Sequence, Tuple, TypedDict, Union, final, type_check_only

import numpy as np
import numpy.typing as npt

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
__version__: str
BUILD_COMMIT: str
CONVENTIONS: str

_Path = Union[str, PathLike[str]]
_Floats = npt.NDArray[np.float64]
_Ints = npt.NDArray[np.int64]
_UInts = npt.NDArray[np.uint64]
_Bools = npt.NDArray[np.bool_]
_Geometry = Literal["normal", "frames", "axis"]
_Plane = Literal["phi-alpha", "phi-d", "d-alpha"]

@final
class StatePoint:
    """A validated state point: phi (0 < phi < 0.9069), alpha (0 < alpha <= 1), the driving as xi or T_0
    (default T_0 = 1), small-disk radius r (default 1)."""

    def __new__(
        cls,
        phi: float,
        alpha: float = 0.8,
        *,
        xi: Optional[float] = None,
        temperature: Optional[float] = None,
        radius: Optional[float] = None,
    ) -> StatePoint: ...
    @property
    def phi(self) -> float: ...
    @property
    def alpha(self) -> float: ...
    @property
    def radius(self) -> float: ...
    @property
    def mass(self) -> float: ...
    @property
    def temperature(self) -> float:
        """T_0, given or from xi by the energy balance."""
    @property
    def xi(self) -> float:
        """The driving strength (given, or the one that holds T_0)."""
    @property
    def number_density(self) -> float:
        """n = phi / (pi r^2), in 1/r^2."""
    @property
    def contact_value(self) -> float: ...
    @property
    def warnings(self) -> list[str]: ...

@final
class Model:
    """The model switches (docs/theory.md section 9) with the command line's defaults; geometry: "normal"
    (default), "frames" or "axis" (the paper's Eq. (2) and every reference value of section 7)."""

    def __new__(
        cls,
        model: Literal["full", "small-k"] = "full",
        normalisation: Literal["physical", "literal"] = "physical",
        subtract_equilibrium: bool = True,
        kick_t_noise: bool = False,
        mean_free_path: Literal["mean-speed", "thermal-speed"] = "mean-speed",
        transport: Literal["elastic-enskog", "garzo-montanero", "garzo-chamorro-vega-reyes"] = "elastic-enskog",
        sonine: bool = False,
        geometry: _Geometry = "normal",
        eos: Literal["henderson", "luding"] = "henderson",
        density_heat_flux: bool = False,
    ) -> Model: ...
    @property
    def model(self) -> str: ...
    @property
    def normalisation(self) -> str: ...
    @property
    def subtract_equilibrium(self) -> bool: ...
    @property
    def kick_t_noise(self) -> bool: ...
    @property
    def mean_free_path(self) -> str: ...
    @property
    def transport(self) -> str: ...
    @property
    def sonine(self) -> bool: ...
    @property
    def geometry(self) -> str: ...
    @property
    def eos(self) -> str: ...
    @property
    def density_heat_flux(self) -> bool: ...
    def with_geometry(self, geometry: _Geometry) -> Model: ...
    def describe(self) -> str: ...

def state(
    phi: Union[float, StatePoint],
    alpha: Optional[float] = None,
    *,
    xi: Optional[float] = None,
    temperature: Optional[float] = None,
    radius: Optional[float] = None,
    model: Optional[Model] = None,
) -> dict[str, float]:
    """The homogeneous-state table of `grancasimir state` (alpha defaults to 0.8)."""

@type_check_only
class Structure(TypedDict):
    k: _Floats
    s_nn: _Floats
    s_nt: _Floats
    s_tt: _Floats
    s_par: _Floats
    s_perp: _Floats
    g: _Floats
    g_ex: _Floats

def structure(
    phi: Union[float, StatePoint],
    alpha: Optional[float] = None,
    k: Optional[npt.ArrayLike] = None,
    *,
    xi: Optional[float] = None,
    temperature: Optional[float] = None,
    radius: Optional[float] = None,
    model: Optional[Model] = None,
) -> Structure:
    """Structure factors and g(k) at the wavenumbers k (1/r), raw reduced units (s_nn not divided by n)."""

@final
class Configuration:
    """A periodic square box of side L with immobile disk intruders (lengths in r)."""

    def __new__(
        cls,
        box_side: float,
        intruders: Sequence[Union[Tuple[float, float, float], Tuple[str, float, float, float]]],
        *,
        small_disk_radius: float = 1.0,
    ) -> Configuration: ...
    @staticmethod
    def from_toml(path: _Path) -> Configuration: ...
    @staticmethod
    def reference_pair(
        box_side: float = 200.0, radius: float = 10.0, distance: float = 30.0
    ) -> Configuration: ...
    @property
    def box_side(self) -> float: ...
    @property
    def names(self) -> list[str]: ...
    @property
    def centres(self) -> _Floats:
        """(n, 2) centres (r)."""
    @property
    def radii(self) -> _Floats: ...
    @property
    def free_area(self) -> float: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def source(self) -> Optional[Path]: ...
    @property
    def phi(self) -> Optional[float]: ...
    @property
    def alpha(self) -> Optional[float]: ...
    @property
    def model(self) -> Model: ...
    def __len__(self) -> int: ...

@final
class Forces:
    """Forces on every intruder: forces[i] = (f_x, f_y) ON intruder i along +x/+y, T_0/r."""

    @property
    def names(self) -> list[str]: ...
    @property
    def centres(self) -> _Floats: ...
    @property
    def radii(self) -> _Floats: ...
    @property
    def forces(self) -> _Floats:
        """(n, 2), T_0/r."""
    @property
    def magnitudes(self) -> _Floats: ...
    @property
    def angles_deg(self) -> _Floats: ...
    @property
    def pair_force(self) -> Optional[float]:
        """F_AB (T_0/r, > 0 repulsion) for two intruders, else None."""
    @property
    def phi(self) -> float: ...
    @property
    def alpha(self) -> float: ...
    @property
    def temperature(self) -> float: ...
    @property
    def cutoff_length(self) -> float: ...
    @property
    def model(self) -> Model: ...
    @property
    def warnings(self) -> list[str]: ...
    def __len__(self) -> int: ...

def forces(
    config: Configuration,
    phi: Optional[float] = None,
    alpha: Optional[float] = None,
    *,
    temperature: Optional[float] = None,
    model: Optional[Model] = None,
    geometry: Optional[_Geometry] = None,
) -> Forces: ...
def pair_force(
    config: Configuration,
    phi: Optional[float] = None,
    alpha: Optional[float] = None,
    *,
    temperature: Optional[float] = None,
    model: Optional[Model] = None,
    geometry: Optional[_Geometry] = None,
) -> float:
    """F_AB of a two-intruder configuration (T_0/r, > 0 repulsion)."""

@type_check_only
class Nonadditivity(TypedDict):
    target: str
    full: _Floats
    pairs: dict[str, _Floats]
    pair_sum: _Floats
    deviation: float

def nonadditivity(
    config: Configuration,
    target: str,
    phi: Optional[float] = None,
    alpha: Optional[float] = None,
    *,
    temperature: Optional[float] = None,
    model: Optional[Model] = None,
    geometry: Optional[_Geometry] = None,
) -> Nonadditivity: ...
def sign_change_packing_fraction(
    config: Configuration,
    alpha: float,
    *,
    model: Optional[Model] = None,
    geometry: Optional[_Geometry] = None,
    lower: float = 0.3,
    upper: float = 0.7,
    tolerance: float = 1e-5,
) -> float: ...

@final
class PressureTable:
    """p_f(D) tabulated for one state point, model and box side; forces on any configuration of that box."""

    def __new__(
        cls,
        phi: float,
        alpha: float = 0.8,
        box_side: float = 200.0,
        *,
        xi: Optional[float] = None,
        temperature: Optional[float] = None,
        radius: Optional[float] = None,
        model: Optional[Model] = None,
        geometry: Optional[_Geometry] = None,
    ) -> PressureTable: ...
    def forces(self, config: Configuration) -> Forces: ...
    def pair_force(self, config: Configuration) -> float: ...
    def pressure(self, chord: float) -> float:
        """p_f(D) in T_0/r^2 for a free chord of length D (r)."""
    @property
    def box_side(self) -> float: ...
    @property
    def cutoff_length(self) -> float: ...
    @property
    def state_point(self) -> StatePoint: ...
    @property
    def model(self) -> Model: ...

@type_check_only
class Interface(TypedDict):
    x: _Floats
    y: _Floats
    phi: _Floats
    d: _Floats
    alpha: _Floats
    branch: _Ints

@type_check_only
class PhaseSlice(TypedDict):
    plane: str
    x_name: str
    y_name: str
    fixed_name: str
    fixed: float
    x: _Floats
    y: _Floats
    f: _Floats
    """(ny, nx): F_AB at (x[j], y[i]), T_0/r, > 0 repulsion."""
    interface: Interface
    others: list[Tuple[float, Interface]]
    surface: list[Tuple[float, Interface]]
    model: Model

def phase_slice(
    plane: _Plane = "phi-alpha",
    fixed: Union[None, float, str] = None,
    *,
    grid: Tuple[int, int] = (60, 60),
    phi_range: Optional[Tuple[float, float]] = None,
    d_range: Optional[Tuple[float, float]] = None,
    alpha_range: Optional[Tuple[float, float]] = None,
    rows: Optional[Sequence[float]] = None,
    others: Optional[Sequence[float]] = None,
    surface: bool = False,
    box_side: float = 200.0,
    radius: float = 10.0,
    tolerance: float = 1e-6,
    quadrature: Literal["sweep", "standard"] = "sweep",
    model: Optional[Model] = None,
    geometry: Optional[_Geometry] = None,
) -> PhaseSlice: ...

@type_check_only
class Equilibrium(TypedDict):
    x: float
    y: float
    kind: Literal["stable", "unstable", "saddle", "degenerate"]
    eigenvalues: _Floats
    jacobian: _Floats
    residual: float

@type_check_only
class Trajectory(TypedDict):
    start: Tuple[float, float]
    points: _Floats
    times: _Floats
    stop: str

@type_check_only
class PointForce(TypedDict):
    name: str
    x: float
    y: float
    f_x: float
    f_y: float
    f_abs: float
    angle_deg: float

@type_check_only
class ForceField(TypedDict):
    x: _Floats
    y: _Floats
    f_x: _Floats
    """(ny, nx): force ON the test intruder along +x at (x[j], y[i]), T_0/r, NaN where excluded."""
    f_y: _Floats
    excluded: _Bools
    attraction: _Floats
    attractive_outline: _Floats
    attractive_fraction: float
    force_free_fraction: float
    near_zero_fraction: float
    angle_histogram: list[int]
    equilibria: list[Equilibrium]
    trajectories: list[Trajectory]
    points: list[PointForce]
    window: Tuple[float, float, float, float]
    model: Model
    warnings: list[str]

def force_field(
    config: Optional[Configuration] = None,
    phi: Optional[float] = None,
    alpha: Optional[float] = None,
    *,
    temperature: Optional[float] = None,
    model: Optional[Model] = None,
    geometry: Optional[_Geometry] = None,
    test_radius: float = 10.0,
    exclusion_factor: float = 1.5,
    grid: Tuple[int, int] = (100, 100),
    window: Optional[Tuple[float, float, float, float]] = None,
    trajectories: Literal["grid", "ring", "none"] = "grid",
    seeds: int = 9,
    ring_radius: Optional[float] = None,
    ring_count: int = 48,
    starts: Optional[Sequence[Tuple[float, float]]] = None,
    points: Optional[Sequence[Tuple[float, float]]] = None,
    ode_tolerance: float = 1e-6,
) -> ForceField: ...

@type_check_only
class Records(TypedDict):
    index: _Ints
    start_time: _Floats
    duration: _Floats
    collisions: _UInts
    force: _Floats
    """(n_intervals, n_intruders, 2): force on each intruder along +x/+y, T_0/r."""
    temperature: _Floats
    collision_frequency: _Floats
    pressure: _Floats
    guard_firings: _UInts

@final
class Simulation:
    """An event-driven MD run set up as `grancasimir md` sets it up (same seed, same trajectory)."""

    def __new__(
        cls,
        config: Optional[Configuration] = None,
        phi: Optional[float] = None,
        alpha: Optional[float] = None,
        *,
        intervals: Optional[int] = None,
        tau: Optional[float] = None,
        warmup: Optional[float] = None,
        seed: Optional[int] = None,
        kick_rate: Optional[float] = None,
        schedule: Optional[Literal["per-disk", "global"]] = None,
        samples: Optional[int] = None,
        checkpoint_minutes: Optional[float] = None,
    ) -> Simulation: ...
    def warm_up(self) -> float: ...
    def run_intervals(self, count: int) -> Records: ...
    def records(self) -> Records: ...
    def results(self) -> dict[str, Any]: ...
    def save_checkpoint(self, path: _Path) -> Path: ...
    @staticmethod
    def load_checkpoint(path: _Path, replica: int = 0) -> Simulation: ...
    @property
    def state_digest(self) -> str: ...
    @property
    def disk_count(self) -> int: ...
    @property
    def intervals_done(self) -> int: ...
    @property
    def is_warmed_up(self) -> bool: ...
    @property
    def seed(self) -> int: ...
    @property
    def intruder_names(self) -> list[str]: ...
    @property
    def phi(self) -> float: ...
    @property
    def alpha(self) -> float: ...
    @property
    def settings(self) -> dict[str, Any]: ...
