"""The result classes of one operating point and of a map: ``SteadyState``,
``SimulationResult``, ``MapResult``; what the native module returns (dicts of NumPy arrays, the
core's field names) as objects with SI names, ``__repr__`` and ``to_dataframe()``."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _compactor
from ._tables import (PHASE_LETTERS, DataFrame, PHASES, SIMULATION_SERIES, Array, FloatArray,
                      count_column, pandas_column, pandas_module, renamed, text)

@dataclass(frozen=True)
class SteadyState:
    """The steady state one operating point reaches from rest: its mode and figures.

    What ``classify`` returns and what ``MapResult.cell`` gives for one cell of a map.

    Attributes
    ----------
    mode : str
        The operating mode, one of ``MODES`` (``"periodic_loss_of_contact"``, ...).
    period : int or None
        Period in exciter periods, when one was confirmed.
    touchdowns : int or None
        Touchdowns per ``period`` exciter periods (per period when no period was found).
    peak_force_n : float
        Largest soil (contact) force over the steady state, N.
    mean_peak_force_n : float
        Mean of the force maxima, N.
    min_force_n : float
        Smallest soil force, N (0 with any flight).
    contact_fraction : float
        Share of time in contact, 0 to 1.
    plate_p2p_m : float
        Peak-to-peak of the plate relative to the plastic surface, m.
    frame_p2p_m : float
        Peak-to-peak of the frame relative to the plastic surface, m.
    settlement_rate_m_s : float
        Plastic settlement rate, m/s.
    soil_power_w : float
        Energy into the soil per second, W.
    soil_energy_per_period_j : float
        Energy into the soil per exciter period, J.
    exciter_power_w : float
        Mean drive power (the exciter's work on the plate per second), W.
    lyapunov_per_s : float or None
        Largest Lyapunov exponent, 1/s (computed for cells without a period).
    lyapunov_error_per_s : float or None
        Standard error of ``lyapunov_per_s``, 1/s.
    multiplier_modulus : float or None
        Modulus of the leading Floquet multiplier of the orbit (below 1: stable).
    multiplier_arg_deg : float or None
        Argument of the leading multiplier, degrees (0: a fold, 180: a period doubling nears).
    chaotic_transient_periods : int or None
        Where the run was chaotic for a while and then settled onto the orbit of ``mode``: the
        periods before it followed the orbit; ``None`` without a chaotic transient.
    newton_iterations : int
        Newton iterations of the orbit search.
    periods_run : int
        Exciter periods integrated.
    steps : int
        Accepted integrator steps.
    events : int
        Events located.
    stop : str
        Why the classification stopped (``"orbit_converged"``, ...).
    note : str or None
        How the label was decided where not by a converged orbit, else ``None``.
    error : str or None
        The error of a failed cell (mode ``"failed"``), else ``None``.
    """

    mode: str
    period: Optional[int]
    touchdowns: Optional[int]
    peak_force_n: float
    mean_peak_force_n: float
    min_force_n: float
    contact_fraction: float
    plate_p2p_m: float
    frame_p2p_m: float
    settlement_rate_m_s: float
    soil_power_w: float
    soil_energy_per_period_j: float
    exciter_power_w: float
    lyapunov_per_s: Optional[float]
    lyapunov_error_per_s: Optional[float]
    multiplier_modulus: Optional[float]
    multiplier_arg_deg: Optional[float]
    chaotic_transient_periods: Optional[int]
    newton_iterations: int
    periods_run: int
    steps: int
    events: int
    stop: str
    note: Optional[str]
    error: Optional[str]

    @classmethod
    def _from_native(cls, figures: Mapping[str, Any]) -> "SteadyState":
        values: Dict[str, Any] = {}
        # FIGURE_KINDS also gives the kinds of a map's compaction-value columns, which a
        # steady state does not carry: its figures are FIGURES.
        for name in _compactor.FIGURES:
            kind = _compactor.FIGURE_KINDS[name]
            v = figures[name]
            if kind == "text":
                values[name] = text(v)
            elif kind == "count":
                values[name] = None if v is None else int(v)
            elif kind == "optional_float":
                values[name] = None if v is None or v != v else float(v)
            else:
                values[name] = float(v)
        return cls(**values)

    def to_dict(self) -> Dict[str, Union[float, int, str, None]]:
        """The figures as a dict, keys in the order of ``FIGURES`` (``map.csv``'s columns).

        Returns
        -------
        dict
            Figure name -> value.
        """
        return dataclasses.asdict(self)

    def __repr__(self) -> str:
        if self.mode == "failed":
            return f"<SteadyState failed: {self.error}>"
        period = f", period {self.period}" if self.period is not None else ""
        n = self.touchdowns
        touchdowns = "" if n is None else f", {n} touchdown{'' if n == 1 else 's'}"
        return (f"<SteadyState {self.mode}{period}{touchdowns}: peak force "
                f"{self.peak_force_n / 1e3:.1f} kN, contact {100 * self.contact_fraction:.0f} %>")


@dataclass(frozen=True, repr=False)
class SimulationResult:
    """A simulated run: its time series, events and per-period figures (``simulate``).

    Attributes
    ----------
    scenario : str
        The scenario's name.
    period_s : float
        The exciter period, s.
    series : dict of str to numpy.ndarray
        The recorded signals, one float64 array each: ``t_s``, ``z1_m``, ``z2_m`` (plate and
        frame, m, down), ``v1_m_s``, ``v2_m_s``, ``a1_m_s2``, ``a2_m_s2``, ``gap_m``,
        ``z_e_m``, ``z_p_m`` (elastic and plastic soil surface), ``contact_force_n``
        (``F_b``), ``exciter_force_n`` (``F_ex``), ``buffer_force_n`` (``F_r``),
        ``exciter_angle_rad``, and ``phase`` (int8 codes into ``PHASES``: 0 loading,
        1 unloading, 2 flight).
    units : dict of str to str
        Signal name -> unit.
    events : dict of str to numpy.ndarray
        The events of the recorded span: ``t_s``, ``kind`` (``force_peak``, ``force_valley``,
        ``lift_off``, ``touchdown``), ``from_phase``, ``to_phase`` (``PHASES`` names),
        ``force_before_n``, ``force_after_n``.
    periods : dict of str to numpy.ndarray
        Figures of each recorded exciter period: ``index``, ``t_start_s``,
        ``peak_force_n``, ``min_force_n``, ``contact_time_s``, ``flight_time_s``,
        ``touchdowns``, ``plastic_settlement_m``, ``soil_energy_j``, ``exciter_energy_j``,
        ``plate_p2p_m``, ``frame_p2p_m``.
    counts : dict of str to int
        The run's integrator counts: steps, rejected steps, right-hand-side evaluations,
        events by kind, periods.
    """

    scenario: str
    period_s: float
    series: Dict[str, Array]
    units: Dict[str, str]
    events: Dict[str, Array]
    periods: Dict[str, Array]
    counts: Dict[str, int]

    @classmethod
    def _from_native(cls, d: Mapping[str, Any]) -> "SimulationResult":
        series, units = renamed(d["series"], d["units"], SIMULATION_SERIES)
        if "phase" in series:
            series["phase"] = np.asarray(series["phase"]).astype(np.int8)
        ev = dict(d["events"])
        events = {
            "t_s": ev["t_s"],
            "kind": ev["kind"],
            "from_phase": np.array([PHASE_LETTERS[x] for x in ev["from"]], dtype=object),
            "to_phase": np.array([PHASE_LETTERS[x] for x in ev["to"]], dtype=object),
            "force_before_n": ev["force_before_n"],
            "force_after_n": ev["force_after_n"],
        }
        return cls(scenario=str(d["scenario"]), period_s=float(d["period_s"]),
                   series=series, units=units, events=events,
                   periods=dict(d["periods"]), counts=dict(d["counts"]))

    def to_dataframe(self, table: str = "series") -> DataFrame:
        """One of the result's tables as a ``pandas.DataFrame``.

        Parameters
        ----------
        table : {"series", "events", "periods"}
            ``"series"``: one row per sample, indexed by ``t_s``, ``phase`` as a categorical of
            ``PHASES``; ``"events"``: one row per event; ``"periods"``: one row per exciter
            period, indexed by ``index``.

        Returns
        -------
        pandas.DataFrame
            The table.

        Raises
        ------
        ImportError
            When pandas is not installed.
        ValueError
            For another ``table``.
        """
        pd = pandas_module()
        if table == "series":
            columns = dict(self.series)
            if "phase" in columns:
                columns["phase"] = pd.Categorical.from_codes(columns["phase"], PHASES)
            return pd.DataFrame(columns).set_index("t_s")
        if table == "events":
            return pd.DataFrame(self.events)
        if table == "periods":
            return pd.DataFrame(self.periods).set_index("index")
        raise ValueError(f"table = {table!r}: expected \"series\", \"events\" or \"periods\"")

    def __repr__(self) -> str:
        n = len(self.series["t_s"])
        span = f"{self.series['t_s'][0]:.3f}..{self.series['t_s'][-1]:.3f} s" if n else "empty"
        return (f"<SimulationResult {self.scenario}: {n} samples over {span}, "
                f"{len(self.periods.get('index', []))} periods of {self.period_s:.5g} s, "
                f"{len(self.events['t_s'])} events>")


@dataclass(frozen=True, repr=False)
class MapResult:
    """A mode map: the steady state of every cell of a grid (``classify_map``).

    The cells are in C order over ``axes``: the last axis varies fastest, so
    ``result.columns["peak_force_n"].reshape(result.shape)`` (or ``result.grid(...)``) is the
    grid with one dimension per axis, in the order of ``axes``.

    Attributes
    ----------
    scenario : str
        The scenario's name.
    axes : dict of str to numpy.ndarray
        Axis name -> its values, in the order given (the last varies fastest).
    units : dict of str to str
        Axis name -> unit.
    shape : tuple of int
        Values per axis, in the order of ``axes``.
    columns : dict of str to numpy.ndarray
        One value per cell: the axes' coordinates, the figures of ``FIGURES`` (texts as object
        arrays with ``None`` for none, counts as int64 masked arrays masked where absent,
        numbers as float64 with NaN where absent), the compaction values ``cmv``, ``rmv``,
        ``k_b_n_per_m``, ``omega_j`` (float64, NaN for a cell without values) each with its flag
        ``cmv_flag`` ... ``omega_flag`` (``None`` when the value is meaningful, else why not:
        ``"mode"``, ...; docs/ccc.md), on the rocking model the figures per edge
        (``front_touchdowns``, ``rear_touchdowns`` as counts, ``front_peak_force_n`` ...
        ``both_contact_fraction`` and ``dip_ratio`` as float64, ``double_impact`` as bool or
        ``None``), and ``cell`` (the flat index); the columns of the CLI's ``map.csv``.
    counts : dict of str to int
        Cells per mode, every mode of ``MODES``.
    threads : int
        Worker threads used.
    wall_time_s : float
        Wall time of the map, s.
    """

    scenario: str
    axes: Dict[str, FloatArray]
    units: Dict[str, str]
    shape: Tuple[int, ...]
    columns: Dict[str, Array]
    counts: Dict[str, int]
    threads: int
    wall_time_s: float

    @classmethod
    def _from_native(cls, d: Mapping[str, Any]) -> "MapResult":
        axes = {name: values for name, _, values in d["axes"]}
        units = {name: unit for name, unit, _ in d["axes"]}
        columns: Dict[str, Array] = {}
        kinds = _compactor.FIGURE_KINDS
        for name, values in d["columns"].items():
            kind = kinds.get(name)
            if kind == "count":
                columns[name] = count_column(values)
            elif kind == "text":
                columns[name] = np.array([text(v) for v in values], dtype=object)
            else:
                columns[name] = values
        return cls(scenario=str(d["scenario"]), axes=axes, units=units,
                   shape=tuple(len(v) for v in axes.values()), columns=columns,
                   counts=dict(d["counts"]), threads=int(d["threads"]),
                   wall_time_s=float(d["wall_time_s"]))

    def grid(self, name: str) -> Array:
        """A column as the grid: one dimension per axis, in the order of ``axes``.

        Parameters
        ----------
        name : str
            A column name (``"mode"``, ``"peak_force_n"``, an axis, ...).

        Returns
        -------
        numpy.ndarray
            ``columns[name].reshape(shape)`` (a masked array for counts).
        """
        return self.columns[name].reshape(self.shape)

    def cell(self, index: Union[int, Sequence[int]]) -> SteadyState:
        """The steady state of one cell.

        Parameters
        ----------
        index : int or tuple of int
            The flat cell index (the ``cell`` column), or one index per axis.

        Returns
        -------
        SteadyState
            The cell's mode and figures.
        """
        n = int(np.prod(self.shape))
        if isinstance(index, (int, np.integer)):
            flat = int(index)
            if not 0 <= flat < n:
                raise IndexError(f"cell {flat}: expected a flat index from 0 to {n - 1}")
        else:
            idx = tuple(int(i) for i in index)
            if len(idx) != len(self.shape) or not all(0 <= i < k for i, k in zip(idx, self.shape)):
                raise IndexError(f"cell {idx}: expected one index per axis "
                                 f"({', '.join(self.axes)}), below {self.shape}")
            flat = int(np.ravel_multi_index(idx, self.shape))
        figures: Dict[str, Any] = {}
        for name in _compactor.FIGURES:
            v = self.columns[name][flat]
            figures[name] = None if v is np.ma.masked else (v.item() if hasattr(v, "item") else v)
        return SteadyState._from_native(figures)

    def to_dataframe(self, index: bool = True) -> DataFrame:
        """The map as a tidy ``pandas.DataFrame``: one row per cell, in cell order.

        Parameters
        ----------
        index : bool
            ``True``: a ``MultiIndex`` over the axes (level names the axis names);
            ``False``: the axes as ordinary columns.

        Returns
        -------
        pandas.DataFrame
            The columns of ``columns``: ``mode`` a categorical of ``MODES``, counts pandas'
            nullable ``Int64`` (``<NA>`` where absent), texts ``None`` for none.

        Raises
        ------
        ImportError
            When pandas is not installed.
        """
        pd = pandas_module()
        data = {name: pandas_column(pd, v) for name, v in self.columns.items()}
        data["mode"] = pd.Categorical(self.columns["mode"], categories=_compactor.MODES)
        df = pd.DataFrame(data)
        return df.set_index(list(self.axes)) if index else df

    def __repr__(self) -> str:
        dims = " x ".join(str(n) for n in self.shape)
        names = " x ".join(self.axes)
        modes = ", ".join(f"{m} {n}" for m, n in self.counts.items() if n)
        return f"<MapResult {self.scenario}: {dims} cells ({names}): {modes}>"
