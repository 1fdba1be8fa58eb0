"""Vibratory plate compactors on elastic-plastic soil, from Python.

The libraries of the ``compactor`` project (compactor-core, field-io) as a module, every
result an object with SI names (units in every name), ``None`` for absent values and a
``to_dataframe()`` (pandas, optional):

- ``Scenario``: a bundled name such as ``"frame1"`` or a TOML file, with overrides as a dict;
- ``simulate`` -> ``SimulationResult`` (time series, events, per-period figures);
- ``classify`` -> ``SteadyState`` (one operating point's mode and figures);
- ``classify_map`` -> ``MapResult`` (a mode map over scenario axes, C order);
- ``read_recording`` -> ``Recording``, ``forces`` -> ``Forces`` (field recordings);
- ``compare`` -> ``Comparison``, ``fit`` -> ``FitResult`` (the model against a window);
- ``synthesize_recording``: a synthetic recording to try the field functions on.

Every call releases the GIL while it computes. Errors are ``CompactorError`` subclasses
(``ScenarioError``, ``RecordingError``, ``SimulationError``, ``ClassifyError``) carrying the
library's message, or ``ValueError``/``TypeError`` for an argument. docs/python.md is the
reference.

>>> import compactor
>>> compactor.classify(compactor.Scenario("frame3", {"m_a": 1000})).mode
'periodic_loss_of_contact'
"""

from typing import List as _List

from ._api import (
    classify,
    classify_map,
    compare,
    fit,
    forces,
    simulate,
    synthesize_recording,
)
from ._compactor import (
    FIGURES,
    MODE_LABELS,
    MODES,
    ClassifyError,
    CompactorError,
    Recording,
    RecordingError,
    Scenario,
    ScenarioError,
    SimulationError,
    __version__,
    bundled_scenarios,
    read_recording,
)
from ._field import Comparison, Estimate, FitResult, Forces
from ._results import MapResult, SimulationResult, SteadyState
from ._tables import MODE_COLORS, PHASES

__all__ = [
    "FIGURES",
    "MODES",
    "MODE_COLORS",
    "MODE_LABELS",
    "PHASES",
    "ClassifyError",
    "CompactorError",
    "Comparison",
    "Estimate",
    "FitResult",
    "Forces",
    "MapResult",
    "Recording",
    "RecordingError",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "SimulationResult",
    "SteadyState",
    "__version__",
    "bundled_scenarios",
    "classify",
    "classify_map",
    "compare",
    "fit",
    "forces",
    "read_recording",
    "simulate",
    "synthesize_recording",
]


def __dir__() -> _List[str]:
    # The API only: not the private modules the package is made of.
    return list(__all__)
