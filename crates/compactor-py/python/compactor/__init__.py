"""Vibratory plate compactors on elastic-plastic soil, from Python.

The libraries of the ``compactor`` project (compactor-core, field-io) as a module:

- ``Scenario`` (a bundled name such as ``"frame1"``, or a TOML file, with overrides as a dict);
- ``simulate`` (time series and events as NumPy arrays), ``classify`` (one cell's figures);
- ``map`` (a mode map's columns as NumPy arrays and the counts per mode; ``to_dataframe``);
- ``read_recording``, ``forces`` (field recordings and their reconstructed forces);
- ``compare``, ``fit`` (the model against a measured window).

Every call releases the GIL while it computes; errors are ``CompactorError`` subclasses
(``ScenarioError``, ``RecordingError``, ``SimulationError``) carrying the library's message,
or ``ValueError``/``TypeError`` for an argument.

>>> import compactor
>>> compactor.classify(compactor.Scenario("frame3", {"m_a": 1000}))["mode"]
'periodic_loss_of_contact'
"""

import importlib
from typing import Any, Dict

from ._compactor import (
    FIGURES,
    MODE_LABELS,
    MODES,
    CompactorError,
    Recording,
    RecordingError,
    Scenario,
    ScenarioError,
    SimulationError,
    __version__,
    bundled_scenarios,
    classify,
    compare,
    fit,
    forces,
    map,
    read_recording,
    simulate,
)

__all__ = [
    "FIGURES",
    "MODE_LABELS",
    "MODES",
    "CompactorError",
    "Recording",
    "RecordingError",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "__version__",
    "bundled_scenarios",
    "classify",
    "compare",
    "fit",
    "forces",
    "map",
    "read_recording",
    "simulate",
    "to_dataframe",
]


def to_dataframe(result: Dict[str, Any]) -> Any:
    """A ``pandas.DataFrame`` of a table in ``result``.

    ``result`` is what ``map`` returns (its ``columns``: one row per cell, the columns of
    ``map.csv``), or a dict of equally long arrays such as ``simulate(...)["series"]`` or
    ``["events"]``. Needs pandas (``pip install pandas``); raises ``ImportError`` saying so.
    """
    try:
        pandas = importlib.import_module("pandas")
    except ImportError as e:
        raise ImportError(
            "compactor.to_dataframe needs pandas: pip install pandas "
            '(or use the columns directly: result["columns"] is a dict of NumPy arrays)'
        ) from e
    columns = result["columns"] if "columns" in result else result
    return pandas.DataFrame(columns)
