"""Type stubs of spanfe. Units are SI throughout (m, kg, N, Pa, s, Hz); positions are
metres from the left support. Array shapes: k modes, s stations, F frequencies, P probes,
A attachments, S recorded time steps."""

import os
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
ComplexArray = npt.NDArray[np.complex128]
PathLike = Union[str, "os.PathLike[str]"]

class InputError(ValueError):
    """Bad input; `str(e)` is the CLI's one line `file: key: reason`."""

    file: str
    key: str
    reason: str

class SolveError(RuntimeError):
    """A computation that could not deliver a trustworthy answer (exit code 1 in the CLI)."""

    reason: str

class Model:
    """A checked span model (immutable; the `with_`/`replace` methods return new ones)."""

    @staticmethod
    def from_toml(path_or_text: Union[PathLike, str], source: Optional[str] = None) -> "Model":
        """A model file (str path or os.PathLike) or TOML text (has a newline or `=`)."""
    @staticmethod
    def from_dict(d: Mapping[str, Any], source: Optional[str] = None) -> "Model":
        """A dict shaped like the model file; None values count as absent."""
    def replace(self, **changes: Any) -> "Model":
        """Change [conductor] keys (length m, mass_per_length kg/m, tension N, diameter m,
        youngs_modulus Pa, flexural_rigidity N m², axial_rigidity N), name, left, right, or
        whole mesh/damping/gravity dicts and attachments/forces lists; None removes."""
    def with_attachment(
        self,
        position: float,
        mass: Optional[float] = None,
        absorber: Optional[Mapping[str, float]] = None,
        name: Optional[str] = None,
        motion: Optional[Mapping[str, Any]] = None,
    ) -> "Model":
        """One more device at `position` m: rigid `mass` kg and/or an absorber
        {"mass": kg, "stiffness": N/m, "damping": N s/m}."""
    def with_force(self, position: float, amplitude: float, frequency: float) -> "Model":
        """One more harmonic force amplitude·sin(2π f t): m, N, Hz."""
    def to_dict(self) -> Dict[str, Any]: ...
    def to_toml(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def length_m(self) -> float: ...
    @property
    def mass_per_length_kg_m(self) -> float: ...
    @property
    def tension_n(self) -> float: ...
    @property
    def flexural_rigidity_nm2(self) -> float: ...
    @property
    def axial_rigidity_n(self) -> Optional[float]: ...
    @property
    def diameter_m(self) -> Optional[float]: ...
    @property
    def left(self) -> str: ...
    @property
    def right(self) -> str: ...
    @property
    def gravity_m_s2(self) -> Optional[float]: ...
    @property
    def attachments(self) -> List[Dict[str, Any]]: ...
    @property
    def forces(self) -> List[Dict[str, Any]]: ...
    @property
    def span_mass_kg(self) -> float: ...
    def modes(
        self,
        count: Optional[int] = None,
        band: Optional[Tuple[float, float]] = None,
        solver: str = "auto",
        shapes: bool = False,
        stations: int = 401,
    ) -> "ModalResult":
        """Lowest `count` modes (default 12) or every mode in `band` Hz, certified."""
    def aeolian(self) -> "AeolianResult":
        """Aeolian severity per device configuration (needs [aeolian]; `spanfe aeolian`)."""
    def static(self, stations: int = 101) -> "StaticResult":
        """The sagged state under [gravity]."""
    def harmonic(self, frequency: Optional[float] = None, stations: int = 101) -> "HarmonicResult":
        """Steady state under the model's forces at `frequency` Hz."""
    def sweep(
        self, f0: float, f1: float, df: float, probes: Optional[Sequence[float]] = None
    ) -> "SweepResult":
        """Frequency response at f0, f0 + df, … ≤ f1 Hz at the probes (m)."""
    def transient(
        self,
        duration: float,
        dt: Optional[float] = None,
        probes: Optional[Sequence[float]] = None,
        scheme: str = "newmark",
        beta: Optional[float] = None,
        gamma: Optional[float] = None,
        rho_inf: Optional[float] = None,
        rms_periods: Optional[int] = None,
        stations: Optional[int] = None,
        every: Optional[int] = None,
        zeta_fit: Optional[Tuple[float, float]] = None,
        robot_update: str = "woodbury",
    ) -> "TransientResult":
        """Time integration from rest for `duration` s (dt in s)."""
    def track(
        self,
        strategy: str = "all",
        start: Optional[float] = None,
        frequency: Optional[float] = None,
        robot: Optional[str] = None,
        step: float = 0.0875,
        margin: float = 0.2,
        region: Optional[Tuple[float, float]] = None,
        noise: float = 0.0,
        seed: int = 1,
        max_steps: int = 400,
    ) -> List["TrackRun"]:
        """The robot's simulated antinode search, one run per strategy."""

class Mode:
    n: int
    frequency_hz: float
    string_hz: Optional[float]
    beam_hz: Optional[float]
    nodes_m: FloatArray
    antinodes_m: FloatArray
    loop_lengths_m: FloatArray
    modal_mass_kg: float
    estimated_relative_error: float
    residual: float
    axial_energy_fraction: Optional[float]
    attachments: List[Dict[str, Any]]
    shape: Optional[FloatArray]
    """(s,) w at ModalResult.stations_m, peak +1 (with shapes=True)."""
    @property
    def loops(self) -> int: ...

class ModalResult:
    model: str
    n: IntArray
    """(k,) rank of each mode in the spectrum."""
    frequency_hz: FloatArray
    """(k,) Hz."""
    omega_rad_s: FloatArray
    modal_mass_kg: FloatArray
    estimated_relative_error: FloatArray
    residual: FloatArray
    modes: List[Mode]
    certificate: Dict[str, Any]
    mesh: Dict[str, Any]
    solver: Dict[str, Any]
    dofs: int
    stations_m: Optional[FloatArray]
    """(s,) m, with shapes=True."""
    shapes: Optional[FloatArray]
    """(k, s), each mode scaled to a peak of +1, with shapes=True."""
    def to_dict(self) -> Dict[str, Any]:
        """Exactly `spanfe modes --format json`."""
    def to_pandas(self) -> Any: ...
    def __len__(self) -> int: ...
    def __getitem__(self, i: int) -> Mode: ...
    def __iter__(self) -> Iterator[Mode]: ...

class SeverityCurve:
    """One device configuration's severity; arrays have shape (v,), one per wind speed."""
    name: str
    description: str
    damage_per_year: Optional[float]
    life_years: Optional[float]
    wind_speed_m_s: FloatArray
    strouhal_hz: FloatArray
    frequency_hz: FloatArray
    n: IntArray
    y_max_m: FloatArray
    y_max_over_d: FloatArray
    wind_power_w: FloatArray
    self_damping_power_w: FloatArray
    device_power_w: FloatArray
    y_b_m: FloatArray
    clamp_strain_microstrain: FloatArray
    clamp_stress_mpa: FloatArray
    poffenberger_swart_mpa: FloatArray
    strain_pp_over_150: FloatArray
    stress_over_endurance_limit: FloatArray
    stress_over_safe_border_5e8: FloatArray
    wind_curve_in_range: List[bool]
    robot_position_m: List[Optional[float]]
    rows: List[Dict[str, Any]]
    def to_pandas(self) -> Any: ...
    def __len__(self) -> int: ...

class AeolianResult:
    """`spanfe aeolian`: one SeverityCurve per configuration, `result["bare"]` by name."""
    model: str
    wind_power: str
    self_damping: str
    fatigue_class: str
    notes: List[str]
    configurations: List[SeverityCurve]
    def to_dict(self) -> Dict[str, Any]:
        """Exactly `spanfe aeolian --format json`."""
    def __len__(self) -> int: ...
    def __getitem__(self, name: str) -> SeverityCurve: ...

class StaticResult:
    model: str
    x_m: FloatArray
    sag_m: FloatArray
    slope: FloatArray
    tension_n: FloatArray
    midspan_sag_m: float
    max_sag_m: float
    max_sag_position_m: float
    sag_to_span: float
    horizontal_tension_n: float
    max_tension_n: float
    weight_n: float
    unstretched_length_m: float
    arc_length_m: float
    axial_rigidity_n: float
    g_m_s2: float
    irvine_lambda_squared: float
    parabolic_midspan_sag_m: float
    catenary_midspan_sag_m: float
    attachments: List[Dict[str, Any]]
    reactions: Dict[str, Dict[str, float]]
    iterations: int
    load_steps: int
    residual: float
    def to_pandas(self) -> Any: ...

class HarmonicResult:
    model: str
    frequency_hz: float
    omega_rad_s: float
    x_m: FloatArray
    displacement_m: ComplexArray
    amplitude_m: FloatArray
    phase_rad: FloatArray
    rms_displacement_m: FloatArray
    rms_acceleration_m_s2: FloatArray
    attachments: List[Dict[str, Any]]
    input_power_w: float
    conductor_power_w: float
    absorber_power_total_w: float
    dissipated_power_w: float
    damping: str
    elements: int
    dofs: int
    def to_pandas(self) -> Any: ...

class SweepResult:
    model: str
    frequencies_hz: FloatArray
    """(F,) Hz."""
    probes_m: FloatArray
    """(P,) m."""
    response_m: ComplexArray
    """(F, P) complex amplitude, m."""
    amplitude_m: FloatArray
    """(F, P) m."""
    phase_rad: FloatArray
    """(F, P) rad."""
    attachment_names: List[str]
    attachment_amplitude_m: FloatArray
    """(F, A) m."""
    absorber_amplitude_m: FloatArray
    """(F, A) m."""
    absorber_power_w: FloatArray
    """(F, A) W."""
    input_power_w: FloatArray
    """(F,) W."""
    damping: str
    elements: int
    def to_pandas(self) -> Any: ...

class TransientResult:
    model: str
    scheme: str
    dt_s: float
    steps: int
    time_s: FloatArray
    """(S,) s."""
    probes_m: FloatArray
    """(P,) m."""
    displacement_m: FloatArray
    """(S, P) m."""
    velocity_m_s: FloatArray
    """(S, P) m/s."""
    acceleration_m_s2: FloatArray
    """(S, P) m/s²."""
    rms_displacement_m: FloatArray
    amplitude_m: FloatArray
    phase_rad: FloatArray
    attachments: List[Dict[str, Any]]
    energy: Dict[str, FloatArray]
    profile_x_m: FloatArray
    profile_rms_m: FloatArray
    rms_frequency_hz: float
    damping: str
    warnings: List[str]
    def to_pandas(self) -> Any: ...

class TrackRun:
    strategy: str
    frequency_hz: float
    start_m: float
    final_m: float
    converged: bool
    distance_m: float
    time_s: float
    local_maximum_m: float
    error_to_local_maximum_m: float
    quietest_position_m: float
    path_position_m: FloatArray
    path_g_rms_m_s2: FloatArray
    decisions: List[str]
    def to_pandas(self) -> Any: ...

class StudyResult:
    study: str
    model: str
    columns: List[str]
    rows: List[Dict[str, Any]]
    def to_pandas(self) -> Any: ...
    def to_dict(self) -> Dict[str, Any]:
        """Exactly `spanfe study --format json` (values rounded to 10 digits there)."""
    def column(self, name: str) -> List[Any]: ...
    def __len__(self) -> int: ...

class FitResult:
    parameters: List[Dict[str, Any]]
    values: Dict[str, float]
    sigmas: Dict[str, Optional[float]]
    n: IntArray
    measured_hz: FloatArray
    model_hz: FloatArray
    fitted_hz: FloatArray
    rms_relative_difference_model: float
    rms_relative_difference_fitted: float
    correlation: Optional[float]
    iterations: int
    fe_solves: int
    converged: bool
    notes: List[str]
    fitted_model: Model
    def to_pandas(self) -> Any: ...

def study(path: PathLike, shard: Optional[Tuple[int, int]] = None) -> StudyResult:
    """Every configuration of a study file (`spanfe study PATH`)."""

def fit(
    model: Model,
    measured: Union[PathLike, str, Sequence[float], Sequence[Tuple[int, float]], Mapping[int, float]],
    parameters: Optional[Sequence[str]] = None,
    bounds: Optional[Mapping[str, Sequence[Union[float, str]]]] = None,
) -> FitResult:
    """Effective T (N), EI (N m²) [and EA (N)] from measured frequencies (Hz)."""
