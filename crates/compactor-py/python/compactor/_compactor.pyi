"""Type stubs of the package's native half (``compactor._compactor``, private).

Signatures only: the public classes and functions are documented once, in the Rust docstrings
(``Scenario``, ``Recording``, ``read_recording``, ``bundled_scenarios``) or in the Python half
(the rest); ``mypy.stubtest`` checks these signatures against the module as built, and
tests/test_docs.py checks the docstrings against the signatures. The native functions that
the Python half wraps return the core's dicts (``Any`` inside: its own field names).
"""

import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "FIGURES", "FIGURE_KINDS", "MODES", "MODE_LABELS", "ClassifyError", "CompactorError",
    "Recording", "RecordingError", "Scenario", "ScenarioError", "SimulationError", "__version__",
    "bundled_scenarios", "classify", "classify_map", "compare", "fit", "forces",
    "read_recording", "simulate", "synthesize_recording",
]

__version__: str
FIGURES: List[str]
FIGURE_KINDS: Dict[str, str]
MODES: List[str]
MODE_LABELS: Dict[str, str]

class CompactorError(Exception): ...
class ScenarioError(CompactorError): ...
class RecordingError(CompactorError): ...
class SimulationError(CompactorError): ...
class ClassifyError(SimulationError): ...

_PathLike = Union[str, "os.PathLike[str]"]
_OverrideValue = Union[float, int, bool, str]

@final
class Scenario:
    def __new__(
        cls,
        spec: Optional[_PathLike] = None,
        overrides: Optional[Mapping[str, _OverrideValue]] = None,
    ) -> "Scenario": ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def origin(self) -> str: ...
    @property
    def overrides(self) -> List[str]: ...
    @property
    def params(self) -> Dict[str, Dict[str, Union[float, str, bool, None]]]: ...
    @property
    def suspect_units(self) -> List[str]: ...
    @property
    def cone(self) -> Optional[Dict[str, float]]: ...
    def with_overrides(self, overrides: Mapping[str, _OverrideValue]) -> "Scenario": ...

_ScenarioArg = Union[Scenario, _PathLike, None]

def bundled_scenarios() -> List[str]: ...
@final
class Recording:
    @property
    def origin(self) -> str: ...
    @property
    def dt_s(self) -> float: ...
    @property
    def start_unix_s(self) -> Optional[float]: ...
    @property
    def signals(self) -> Dict[str, npt.NDArray[np.float64]]: ...
    @property
    def window(self) -> Optional[Tuple[float, float]]: ...
    @property
    def units(self) -> Dict[str, str]: ...
    @property
    def unmapped(self) -> List[str]: ...
    @property
    def truncated(self) -> Optional[str]: ...
    @property
    def clipped(self) -> List[Dict[str, Union[str, int, float]]]: ...
    def to_dataframe(self) -> Any: ...

def read_recording(
    path: _PathLike, layout: _PathLike, *, window: Optional[Tuple[float, float]] = None
) -> Recording: ...
def simulate(
    scenario: _ScenarioArg = None,
    *,
    periods: int = 200,
    dt_s: Optional[float] = None,
    record_last: Optional[int] = None,
    rtol: Optional[float] = None,
    max_steps: Optional[int] = None,
    samples_per_step: int = 0,
) -> Dict[str, Any]: ...
def classify(
    scenario: _ScenarioArg = None,
    *,
    rtol: Optional[float] = None,
    max_steps_per_period: Optional[int] = None,
    max_periods: Optional[int] = None,
    transient: Optional[int] = None,
    p_max: Optional[int] = None,
) -> Dict[str, Any]: ...
def classify_map(
    scenario: _ScenarioArg,
    axes: Sequence[Tuple[str, Any]],
    *,
    threads: Optional[int] = None,
    rtol: Optional[float] = None,
    max_steps_per_period: Optional[int] = None,
    max_periods: Optional[int] = None,
    transient: Optional[int] = None,
    p_max: Optional[int] = None,
) -> Dict[str, Any]: ...
def forces(
    recording: Recording,
    *,
    offset_deg: Optional[float] = None,
    lowpass_hz: Optional[float] = None,
    remove_accel_bias: bool = True,
) -> Dict[str, Any]: ...
def compare(
    recording: Union[Recording, _PathLike],
    layout: Optional[_PathLike] = None,
    *,
    window: Optional[Tuple[float, float]] = None,
    scenario: _ScenarioArg = None,
    offset_deg: Optional[float] = None,
    scenario_load: bool = False,
) -> Dict[str, Any]: ...
def fit(
    recording: Union[Recording, _PathLike],
    layout: Optional[_PathLike] = None,
    *,
    window: Optional[Tuple[float, float]] = None,
    scenario: _ScenarioArg = None,
    params: Optional[Sequence[str]] = None,
    starts: int = 4,
    bound_factor: float = 5.0,
    reproduced_rms: float = 0.1,
    offset_deg: Optional[float] = None,
    scenario_load: bool = False,
) -> Dict[str, Any]: ...
def synthesize_recording(
    path: _PathLike,
    scenario: _ScenarioArg = None,
    *,
    seconds: float = 10.0,
    format: str = "csv",
    seed: int = 1,
    ideal: bool = False,
    overwrite: bool = False,
) -> Tuple[str, str]: ...
