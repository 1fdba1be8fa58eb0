"""The result classes' shared parts: the tables of SI names, the mode colours, and the
conversions of the native module's columns (texts, counts) for NumPy and pandas.

Every name that the core spells without its unit (``z1``, ``F_b``, ``impact_offset_ms``) is
renamed by these tables, one per kind of result, so a change of the core's names is an edit
here and of nothing a user calls.
"""

from __future__ import annotations

import importlib
from typing import Any, Dict, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.generic]
FloatArray = npt.NDArray[np.float64]
DataFrame = Any
"""A ``pandas.DataFrame``: pandas is optional (imported when a result's ``to_dataframe`` is
called) and has no type information of its own."""
Params = Dict[str, Dict[str, Union[float, str, bool, None]]]
"""A model's parameters: ``machine``, ``soil``, ``load``, ``exciter``, units in the keys."""

MODE_COLORS: Dict[str, str] = {
    # The CLI's map palette, crates/compactor-cli/src/plot/categorical.rs (`mode_color`):
    # Okabe-Ito colours, grey for unresolved, black for failed, brown for rocking.
    "continuous_contact": "#56B4E9",
    "periodic_loss_of_contact": "#009E73",
    "double_jump": "#E69F00",
    "period2_alternating": "#CC79A7",
    "period_n": "#0072B2",
    "chaotic": "#D55E00",
    "quasi_periodic": "#F0E442",
    "unresolved": "#C8C8C8",
    "failed": "#000000",
    "rocking": "#8C564B",
}

# The simulator's channels (compactor_core::simulate::Recorder) -> SI names.
SIMULATION_SERIES = {
    "t_s": "t_s",
    "z1": "z1_m",
    "z2": "z2_m",
    "v1": "v1_m_s",
    "v2": "v2_m_s",
    "a1": "a1_m_s2",
    "a2": "a2_m_s2",
    "gap": "gap_m",
    "z_e": "z_e_m",
    "z_p": "z_p_m",
    "F_b": "contact_force_n",
    "F_ex": "exciter_force_n",
    "F_r": "buffer_force_n",
    "angle": "exciter_angle_rad",
    "phase": "phase",
}

# A recording's reconstructed channels (field_io::Recording::forces) -> SI names.
FORCES_SERIES = {
    "t_s": "t_s",
    "freq": "exciter_freq_hz",
    "angle": "exciter_angle_rad",
    "F_ex": "exciter_force_n",
    "F_ex_x": "exciter_force_x_n",
    "F_b": "contact_force_n",
    "F_lc": "load_cell_force_n",
    "z1_acc": "plate_accel_m_s2",
    "z2_acc": "frame_accel_m_s2",
    "pitch_acc": "pitch_accel_rad_s2",
    "roll_acc": "roll_accel_rad_s2",
}

# The phases of the contact model, by the simulator's code (0, 1, 2) and letter (L, U, F).
PHASES = ("loading", "unloading", "flight")
PHASE_LETTERS = {"L": "loading", "U": "unloading", "F": "flight"}

_UNIT_SUFFIXES = {"m": "m", "m/s": "m_s", "m/s^2": "m_s2", "N": "n", "rad": "rad", "Hz": "hz",
                  "rad/s^2": "rad_s2", "s": "s", "-": ""}


def si_name(name: str, unit: str, table: Mapping[str, str]) -> str:
    """The SI name of a channel: the table's, else the channel's name with its unit's suffix."""
    if name in table:
        return table[name]
    suffix = _UNIT_SUFFIXES.get(unit, unit.replace("/", "_").replace("^", "").lower())
    return f"{name}_{suffix}" if suffix else name


def renamed(values: Mapping[str, Array], units: Mapping[str, str],
             table: Mapping[str, str]) -> Tuple[Dict[str, Array], Dict[str, str]]:
    out: Dict[str, Array] = {}
    out_units: Dict[str, str] = {}
    for name, v in values.items():
        si = si_name(name, units.get(name, "-"), table)
        out[si] = v
        out_units[si] = units.get(name, "-")
    return out, out_units


def pandas_module() -> Any:
    try:
        return importlib.import_module("pandas")
    except ImportError as e:
        raise ImportError(
            "to_dataframe() needs pandas: pip install pandas (or pip install 'compactor[pandas]'); "
            "the same data is in the result's attributes as NumPy arrays"
        ) from e


def text(value: object) -> Optional[str]:
    """The core's text of a figure, ``None`` for none (the native module writes ``""``)."""
    return None if value in ("", None) else str(value)


def count_column(a: Array) -> "np.ma.MaskedArray[Tuple[int, ...], np.dtype[np.int64]]":
    """A count column as int64, masked where absent (the native module gives NaN there)."""
    a = np.asarray(a)
    if a.dtype.kind == "f":
        missing = np.isnan(a)
        ints = np.where(missing, 0, a).astype(np.int64)
    else:
        missing = np.zeros(a.shape, dtype=bool)
        ints = a.astype(np.int64)
    return np.ma.MaskedArray(ints, mask=missing)


def pandas_column(pd: Any, values: Array) -> Any:
    """A column for pandas: masked ints as nullable ``Int64``, others as they are."""
    if isinstance(values, np.ma.MaskedArray) and values.dtype.kind in "iu":
        return pd.arrays.IntegerArray(np.asarray(values.data, dtype=np.int64),
                                      np.ma.getmaskarray(values))
    return values
