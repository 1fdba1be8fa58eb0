"""Type stubs of compactor's native extension (re-exported by ``compactor``)."""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, TypedDict, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "FIGURES", "MODES", "MODE_LABELS", "CompactorError", "ScenarioError", "RecordingError",
    "SimulationError", "Scenario", "Recording", "bundled_scenarios", "simulate", "classify",
    "map", "read_recording", "forces", "compare", "fit", "__version__",
]

__version__: str

FIGURES: List[str]
"""Names of a classification's figures, the columns of ``map.csv`` after the coordinates."""

MODES: List[str]
"""Every operating mode's name, in legend order (``continuous_contact``, ..., ``failed``)."""

MODE_LABELS: Dict[str, str]
"""Mode name -> human label for legends (``"periodic_loss_of_contact"`` -> ``"periodic loss of contact"``)."""

class CompactorError(Exception):
    """Base class of compactor's errors; the message is the library's (file, key, line, what was expected)."""

class ScenarioError(CompactorError):
    """A scenario that cannot be used: an unknown bundled name, an unreadable or invalid file, a bad override."""

class RecordingError(CompactorError):
    """A field recording or sensor layout that cannot be read or processed."""

class SimulationError(CompactorError):
    """A simulation, comparison or fit that failed."""

_PathLike = Union[str, "os.PathLike[str]"]
_OverrideValue = Union[float, int, bool, str]
_ArrayLike = Union[float, Sequence[float], npt.NDArray[Any]]
_FloatArray = npt.NDArray[np.float64]

@final
class Scenario:
    """A validated scenario: machine, soil, load and exciter.

    ``spec`` is a bundled name (``frame1``, ``frame2``, ``frame3``, ``cone-example``) or the
    path of a scenario TOML file (default ``"frame1"``); ``overrides`` maps scenario keys
    (dotted, ``"soil.cone.shear_modulus_pa"``, or paper symbols ``"m_a"``, ``"f"``, ``"k_e"``,
    ``"c_e"``, ``"k_p"``, ``"m_f"``, ``"e"``, ...) to values, applied in order and checked like
    the file (``{"k_p": float("inf")}``: elastic soil). Raises ``ScenarioError``.
    """

    def __new__(
        cls,
        spec: Optional[_PathLike] = None,
        overrides: Optional[Mapping[str, _OverrideValue]] = None,
    ) -> "Scenario": ...
    @property
    def name(self) -> str:
        """Short name, e.g. ``"frame1"``."""
    @property
    def description(self) -> str:
        """One line on what it is."""
    @property
    def source(self) -> str:
        """Where the numbers come from."""
    @property
    def origin(self) -> str:
        """The bundled name or the path it was read from."""
    @property
    def overrides(self) -> List[str]:
        """The overrides applied, as ``"key=value"`` strings in order."""
    @property
    def params(self) -> Dict[str, Any]:
        """The model parameters: ``machine``, ``soil``, ``load``, ``exciter`` (units in the keys)."""
    @property
    def suspect_units(self) -> List[str]:
        """Values that are valid but look a thousand times off, each with the likely unit slip."""
    @property
    def cone(self) -> Optional[Dict[str, float]]:
        """The cone-model soil properties when the soil was given that way, else ``None``."""
    def with_overrides(self, overrides: Mapping[str, _OverrideValue]) -> "Scenario":
        """This scenario's text and overrides, then ``overrides`` (``ScenarioError`` for a fitted one)."""

_ScenarioArg = Union[Scenario, _PathLike, None]

def bundled_scenarios() -> List[str]:
    """The names of the bundled scenarios, in order."""

class _SimulationResult(TypedDict):
    series: Dict[str, _FloatArray]
    """``t_s``, ``z1``, ``z2``, ``v1``, ``v2``, ``a1``, ``a2``, ``gap``, ``z_e``, ``z_p``, ``F_b``, ``F_ex``, ``F_r``, ``angle``, ``phase``."""
    units: Dict[str, str]
    events: Dict[str, npt.NDArray[Any]]
    """``t_s``, ``kind``, ``from``, ``to``, ``force_before_n``, ``force_after_n``."""
    periods: Dict[str, npt.NDArray[Any]]
    """Per recorded period: ``index``, ``t_start_s``, ``peak_force_n``, ``min_force_n``, ``contact_time_s``, ``flight_time_s``, ``touchdowns``, ``plastic_settlement_m``, ``soil_energy_j``, ``exciter_energy_j``, ``plate_p2p_m``, ``frame_p2p_m``."""
    counts: Dict[str, int]
    scenario: str
    period_s: float

def simulate(
    scenario: _ScenarioArg = None,
    *,
    periods: int = 200,
    dt_s: Optional[float] = None,
    record_last: Optional[int] = None,
    rtol: Optional[float] = None,
    max_steps: Optional[int] = None,
    samples_per_step: int = 0,
) -> _SimulationResult:
    """Simulates ``periods`` exciter periods from the static equilibrium.

    Recorded every ``dt_s`` (default T/100) and at every event over the last ``record_last``
    periods (default all, at most 1000). Returns the time series, the events and per-period
    figures as NumPy arrays, and the run's counts. ``samples_per_step``: interior points per
    step for the per-period extremes (64: amplitudes converged to about 2e-7). Raises
    ``SimulationError``, ``ValueError``.
    """

_Figures = Dict[str, Union[float, int, str, None]]

def classify(
    scenario: _ScenarioArg = None,
    *,
    rtol: Optional[float] = None,
    max_steps_per_period: Optional[int] = None,
    max_periods: Optional[int] = None,
    transient: Optional[int] = None,
    p_max: Optional[int] = None,
) -> _Figures:
    """The steady state the machine reaches from rest: one map cell's figures (keys ``FIGURES``).

    ``mode``, ``period`` and ``touchdowns`` (int or ``None``), ``peak_force_n``, ...,
    ``multiplier_modulus`` (float or ``None``), ``stop``, ``note``, ``error`` (str, empty for
    none). A failed run is a ``"failed"`` cell with its ``error``. Defaults as ``compactor map``:
    rtol 1e-8, max_steps_per_period 100000, max_periods 2000, transient 100, p_max 32.
    """

class _MapResult(TypedDict):
    columns: Dict[str, npt.NDArray[Any]]
    """The columns of ``map.csv``: coordinates, ``FIGURES``, ``cell``; one value per cell."""
    counts: Dict[str, int]
    """Cells per mode, every mode of ``MODES``."""
    axes: Dict[str, _FloatArray]
    shape: Tuple[int, ...]
    wall_time_s: float
    threads: int

def map(
    scenario: _ScenarioArg = None,
    *,
    freq_hz: _ArrayLike,
    m_a_kg: Optional[_ArrayLike] = None,
    hold_down_n: Optional[_ArrayLike] = None,
    k_e_n_per_m: Optional[_ArrayLike] = None,
    soil_stiffness_only: bool = False,
    threads: Optional[int] = None,
    rtol: Optional[float] = None,
    max_steps_per_period: Optional[int] = None,
    max_periods: Optional[int] = None,
    transient: Optional[int] = None,
    p_max: Optional[int] = None,
) -> _MapResult:
    """Classifies every cell of a grid (frequency fastest, then load, then soil stiffness).

    The same cells as ``compactor map`` for the same scenario, axes and settings, on any
    number of threads. ``m_a_kg`` defaults to the scenario's load; ``hold_down_n`` gives the
    load as a force instead. Ctrl-C stops it within 256 cells. Raises ``ValueError``;
    an axis value that looks like a unit slip gives a ``UserWarning`` (computed as given).
    """

@final
class Recording:
    """A field recording on one uniform time axis in SI units (made by ``read_recording``)."""

    @property
    def origin(self) -> str:
        """The file it was read from."""
    @property
    def dt_s(self) -> float:
        """The sample interval, s."""
    @property
    def start_unix_s(self) -> Optional[float]:
        """Unix time of ``t = 0``, s, when the file has one."""
    @property
    def signals(self) -> Dict[str, _FloatArray]:
        """``t_s`` and one array per signal (canonical names, SI units, NaN in gaps)."""
    @property
    def units(self) -> Dict[str, str]:
        """Signal name -> SI unit."""
    @property
    def unmapped(self) -> List[str]:
        """Columns or topics the layout does not use."""
    @property
    def truncated(self) -> Optional[str]:
        """Where the file stops before its end, else ``None``."""
    @property
    def clipped(self) -> List[Dict[str, Any]]:
        """Signals with samples at their sensor's range (``name``, ``source``, ``samples``, ``range_si``)."""

def read_recording(
    path: _PathLike, layout: _PathLike, *, window: Optional[Tuple[float, float]] = None
) -> Recording:
    """Reads a DAQ CSV export or an MCAP log with its layout TOML; ``window`` reads only that stretch and 1 s either side. Raises ``RecordingError``."""

class _ForcesResult(TypedDict):
    series: Dict[str, _FloatArray]
    """``t_s``, ``freq``, ``angle``, ``F_ex``, ``F_ex_x``, ``F_b``, ``F_lc``, ``z1_acc``, ``z2_acc``, ``pitch_acc``, ``roll_acc``."""
    units: Dict[str, str]
    exciter: Dict[str, Any]
    """``rotation``, ``offset_deg``, ``calibration``, ``pulses``, ``pulse_events``, ``thresholds_v``."""

def forces(
    recording: Recording,
    *,
    offset_deg: Optional[float] = None,
    lowpass_hz: Optional[float] = None,
    remove_accel_bias: bool = True,
) -> _ForcesResult:
    """Reconstructs the exciter angle, ``F_ex`` and ``F_b`` of a recording (docs/field-io.md). Raises ``RecordingError``."""

def compare(
    recording: Union[Recording, _PathLike],
    layout: Optional[_PathLike] = None,
    *,
    window: Tuple[float, float],
    scenario: _ScenarioArg = None,
    offset_deg: Optional[float] = None,
    scenario_load: bool = False,
) -> Dict[str, Any]:
    """The model with the window's measured frequency and load against the measured ``F_b``.

    Returns ``params``, ``sim`` (figures as ``classify``), ``field``, ``modes_equal`` (``None``
    under 10 exciter periods, ``window_periods``: too short to classify), ``aligned`` (arrays), ``agreement`` and ``window`` (the measured arrays). Raises
    ``RecordingError``, ``SimulationError``. Warns (``UserWarning``) of a scenario override of
    the frequency, or of ``m_a`` unless ``scenario_load``: the measured values replace them.
    """

def fit(
    recording: Union[Recording, _PathLike],
    layout: Optional[_PathLike] = None,
    *,
    window: Tuple[float, float],
    scenario: _ScenarioArg = None,
    params: Optional[Sequence[str]] = None,
    starts: int = 4,
    bound_factor: float = 5.0,
    reproduced_rms: float = 0.1,
    offset_deg: Optional[float] = None,
    scenario_load: bool = False,
) -> Dict[str, Any]:
    """Fits the soil (``params``: default ``k_e``, ``c_e``, ``k_p``; also ``m_a``, ``phase``) to a measured window.

    Returns ``reproduced``, ``verdict``, ``estimates``, ``correlation``, ``starts``,
    ``params``, ``comparison`` (as ``compare``) and ``scenario`` (a ``Scenario`` of the fitted
    parameters). Raises ``RecordingError``, ``SimulationError``, ``ValueError``.
    """
