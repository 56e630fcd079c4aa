"""Type stubs of jkrdem: keyword names, defaults and units (SI) as the CLI's flags."""

import os
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

class SimulationError(RuntimeError):
    """A simulation that failed (a result outside what the model resolves)."""

    # what failed: the engine's "overlap", "step_too_long", "non_finite",
    # "lost_contact" or "param"; "scene" (a scene's own computation) or "analysis"
    kind: str

_Partner = Literal["rigid-wall", "wall", "particle"]
_Break = Literal["marshall", "lammps"]
_Floats = Union[npt.ArrayLike, Sequence[float]]

class ImpactColumns(TypedDict):
    v_in: npt.NDArray[np.float64]  # incident speed [m/s]
    v_out: npt.NDArray[np.float64]  # rebound speed [m/s]
    e: npt.NDArray[np.float64]  # restitution v_out / v_in [-]
    stuck: npt.NDArray[np.bool_]  # the particle stuck
    max_overlap: npt.NDArray[np.float64]  # maximum overlap [m]
    contact_time: npt.NDArray[np.float64]  # contact time [s]
    steps: npt.NDArray[np.int64]  # integrator steps

def impact(
    velocities: _Floats,
    *,
    radius: float,  # particle radius [m]
    density: float,  # particle density [kg/m^3]
    youngs: float,  # particle Young's modulus [Pa]
    poisson: float,  # particle Poisson ratio [-], in (-1, 0.5)
    surface_energy: float,  # surface energy gamma of the pair [J/m^2]
    damping: Optional[float] = None,  # damping coefficient alpha >= 0 (or restitution)
    restitution: Optional[float] = None,  # target Hertzian restitution in (0, 1] (or damping)
    wall_youngs: Optional[float] = None,  # elastic wall's Young's modulus [Pa]
    wall_poisson: Optional[float] = None,  # elastic wall's Poisson ratio [-]
    partner: Optional[_Partner] = None,  # default: rigid wall, or wall with wall_youngs
    break_rule: _Break = "marshall",  # the CLI's --break
    step: float = 0.2,  # integrator step parameter h in (0, 1]
) -> ImpactColumns:
    """Normal impacts at the speeds `velocities` [m/s] (1-D), as `jkrdem impact`."""
    ...

def sticking_velocity(
    *,
    radius: float,
    density: float,
    youngs: float,
    poisson: float,
    surface_energy: float,
    damping: Optional[float] = None,
    restitution: Optional[float] = None,
    wall_youngs: Optional[float] = None,
    wall_poisson: Optional[float] = None,
    partner: Optional[_Partner] = None,
    break_rule: _Break = "marshall",
    step: float = 0.2,
    rel_tol: float = 1e-6,  # relative tolerance of the search, in (0, 0.1)
) -> float:
    """The sticking velocity v_crit [m/s], as `jkrdem sticking`."""
    ...

def oblique(
    *,
    radius: float,
    density: float,
    youngs: float,
    poisson: float,
    surface_energy: float,
    damping: Optional[float] = None,
    restitution: Optional[float] = None,
    wall_youngs: Optional[float] = None,
    wall_poisson: Optional[float] = None,
    partner: Optional[_Partner] = None,
    break_rule: _Break = "marshall",
    step: float = 0.2,
    angle: Optional[_Floats] = None,  # angles [deg from the normal, in [0, 90)], with speed
    speed: Optional[float] = None,  # impact speed [m/s], with angle
    normal_speed: Optional[float] = None,  # normal speed [m/s], with tangential_speed
    tangential_speed: Optional[_Floats] = None,  # tangential speeds [m/s], with normal_speed
    spin: float = 0.0,  # incident spin [rad/s]
    partner_spin: float = 0.0,  # partner particle's spin [rad/s]
    friction: float = 0.3,  # sliding friction mu >= 0
    theta_crit: float = 0.01,  # critical rolling angle [rad]
    tangential_damping: Optional[float] = None,  # alpha_t (default: the normal alpha)
    rolling_damping: Optional[float] = None,
    rolling_stiffness: Optional[float] = None,  # k_roll [N/m]
    rolling_stiffness_factor: float = 1.0,
    rolling_friction: Optional[float] = None,  # mu_r [-]
    no_rolling: bool = False,
    slip_rule: Literal["total", "spring"] = "total",
) -> Dict[str, npt.NDArray[Any]]:  # float64 columns; "regime" a str array
    """Oblique impacts, as `jkrdem oblique`: the columns of its CSV."""
    ...

class FitResult(TypedDict):
    values: Dict[str, float]  # alpha [-], v_c0 [m/s], surface_energy [J/m^2], combination, sticking_velocity [m/s], reduced_chi2, misfit_flags
    sd: Dict[str, float]
    misfit: List[str]
    warnings: List[str]
    # determined / not_determined: names; statement: in words; ridge: (youngs [Pa],
    # surface_energy [J/m^2]) pairs that all reproduce the fitted curve
    identifiability: Dict[str, Any]

def fit(
    v_in: _Floats,  # measured incident speeds [m/s]
    e: _Floats,  # measured restitution [-]
    e_sd: Optional[_Floats] = None,  # its standard deviations [-]
    *,
    radius: float,  # [m]
    density: float,  # [kg/m^3]
    youngs: float,  # the modulus chosen for the DEM set [Pa]
    poisson: float,  # [-]
    wall_youngs: Optional[float] = None,
    wall_poisson: Optional[float] = None,
    partner: Optional[_Partner] = None,
    break_rule: _Break = "marshall",
) -> FitResult:
    """Fit damping and gamma^(5/6) E^(-1/3) to restitution data, as `jkrdem fit --data`."""
    ...

def run_study(
    path: Union[str, os.PathLike[str]],
    output: Optional[Union[str, os.PathLike[str]]] = None,
    overrides: Optional[Union[Mapping[str, Any], Sequence[str]]] = None,
    *,
    overwrite: bool = False,
    progress: Optional[bool] = None,
) -> Dict[str, Any]:
    """Run a study file as `jkrdem run`; its summary JSON as a dict (plus "_run")."""
    ...

class Packing(TypedDict):
    positions: npt.NDArray[np.float64]  # (N, 3) particle centres [m]
    radii: npt.NDArray[np.float64]  # (N,) [m]
    contacts: npt.NDArray[np.int64]  # (N,) particle-particle contacts
    wall_contacts: npt.NDArray[np.int64]  # (N,) contacts with the wall
    local_packing_fraction: npt.NDArray[np.float64]  # (N,) Voronoi cell fraction [-]
    in_slab: npt.NDArray[np.bool_]  # (N,) in the bulk slab the summary measures
    id: npt.NDArray[np.int64]  # (N,)

def read_packing(folder: Union[str, os.PathLike[str]]) -> Packing:
    """A packing study's particles.csv as arrays (positions (N, 3) [m], radii [m], contacts)."""
    ...
