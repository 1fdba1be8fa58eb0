"""The result classes of field recordings: ``Forces``, ``Comparison``, ``FitResult`` (with
its ``Estimate``s); the native module's dicts as objects with SI names, ``__repr__`` and
``to_dataframe()``."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Dict, List, Mapping, Optional, Union

import numpy as np

from ._results import SteadyState
from ._tables import FORCES_SERIES, DataFrame, FloatArray, Params, pandas_module, renamed

if TYPE_CHECKING:
    from ._compactor import Scenario


@dataclass(frozen=True, repr=False)
class Comparison:
    """The model against a measured window: modes and soil forces (``compare``).

    Attributes
    ----------
    params : dict
        The simulated model's parameters (``machine``, ``soil``, ``load``, ``exciter``).
    sim : SteadyState
        The simulated steady state.
    field_mode : str
        The mode read from the measured soil force (never ``"chaotic"``: no exponent).
    field_period : int or None
        The measured force's period in exciter periods, if one repeats.
    field_touchdowns : int or None
        Measured touchdowns per ``field_period`` periods.
    modes_equal : bool or None
        Whether the modes agree; ``None`` for a window under 10 exciter periods.
    window_periods : float
        Exciter periods in the window.
    agreement : dict of str to float or int or None
        ``rms_error_n``, ``rms_error_rel`` (of the measured peak), ``correlation``,
        ``field_peak_n``, ``sim_peak_n``, ``peak_error_rel``, ``impact_offset_s`` (median of
        simulated minus measured impact time, s; ``None`` when no impact matched),
        ``field_impacts``, ``matched_impacts``, ``exciter_rms_delta_rel``.
    measured : dict of str to numpy.ndarray
        The measured window: ``t_s``, ``exciter_angle_rad``, ``exciter_freq_hz``,
        ``exciter_force_n``, ``contact_force_n``.
    simulated : dict of str to numpy.ndarray
        The aligned simulation at the measured samples: ``t_s`` (simulated time),
        ``contact_force_n``, ``exciter_force_n``.
    hold_down_n : float or None
        The measured hold-down force (load cell), N, when the recording has one.
    """

    params: Params
    sim: SteadyState
    field_mode: str
    field_period: Optional[int]
    field_touchdowns: Optional[int]
    modes_equal: Optional[bool]
    window_periods: float
    agreement: Dict[str, Union[float, int, None]]
    measured: Dict[str, FloatArray]
    simulated: Dict[str, FloatArray]
    hold_down_n: Optional[float]

    @classmethod
    def _from_native(cls, d: Mapping[str, Any]) -> "Comparison":
        a = dict(d["agreement"])
        ms = a.pop("impact_offset_ms")
        a["impact_offset_s"] = None if ms is None else ms / 1000.0
        w = d["window"]
        al = d["aligned"]
        f = d["field"]
        return cls(
            params=d["params"],
            sim=SteadyState._from_native(d["sim"]),
            field_mode=f["mode"], field_period=f["period"],
            field_touchdowns=f["touchdowns"],
            modes_equal=d["modes_equal"],
            window_periods=float(d["window_periods"]),
            agreement=a,
            measured={
                "t_s": np.asarray(w["time_s"], dtype=np.float64),
                "exciter_angle_rad": np.asarray(w["angle_rad"], dtype=np.float64),
                "exciter_freq_hz": np.asarray(w["freq_hz"], dtype=np.float64),
                "exciter_force_n": np.asarray(w["exciter_force_n"], dtype=np.float64),
                "contact_force_n": np.asarray(w["soil_force_n"], dtype=np.float64),
            },
            simulated={
                "t_s": np.asarray(al["sim_time_s"], dtype=np.float64),
                "contact_force_n": np.asarray(al["soil_force_n"], dtype=np.float64),
                "exciter_force_n": np.asarray(al["exciter_force_n"], dtype=np.float64),
            },
            hold_down_n=w["hold_down_n"],
        )

    def to_dataframe(self) -> DataFrame:
        """The measured and the simulated forces side by side, one row per measured sample.

        Returns
        -------
        pandas.DataFrame
            Indexed by the measured ``t_s``: ``measured_contact_force_n``,
            ``simulated_contact_force_n``, ``measured_exciter_force_n``,
            ``simulated_exciter_force_n``, ``exciter_angle_rad``, ``simulated_t_s``.

        Raises
        ------
        ImportError
            When pandas is not installed.
        """
        pd = pandas_module()
        m, s = self.measured, self.simulated
        return pd.DataFrame({
            "t_s": m["t_s"],
            "measured_contact_force_n": m["contact_force_n"],
            "simulated_contact_force_n": s["contact_force_n"],
            "measured_exciter_force_n": m["exciter_force_n"],
            "simulated_exciter_force_n": s["exciter_force_n"],
            "exciter_angle_rad": m["exciter_angle_rad"],
            "simulated_t_s": s["t_s"],
        }).set_index("t_s")

    def __repr__(self) -> str:
        def share(key: str, sign: str = "") -> str:
            v = self.agreement.get(key)
            return "-" if v is None else f"{100 * v:{sign}.1f} %"

        corr = self.agreement.get("correlation")
        return (f"<Comparison {self.sim.mode} (model) vs {self.field_mode} (field) over "
                f"{self.window_periods:.1f} periods: RMS error {share('rms_error_rel')} of the "
                f"peak, peak {share('peak_error_rel', '+')}, correlation "
                f"{'-' if corr is None else f'{corr:.3f}'}>")


@dataclass(frozen=True)
class Estimate:
    """One fitted parameter of a ``FitResult``.

    Attributes
    ----------
    name : str
        The parameter (``"k_e"``, ``"c_e"``, ``"k_p"``, ``"m_a"``, ``"phase"``).
    unit : str
        Its unit (``"N/m"``, ``"N s/m"``, ``"kg"``, ``"rad"``), that of the three values.
    start : float
        Where the fit started.
    value : float
        The estimate.
    std_error : float
        Its standard error.
    at_bound : bool
        Whether the estimate sits at a bound of the search.
    """

    name: str
    unit: str
    start: float
    value: float
    std_error: float
    at_bound: bool


@dataclass(frozen=True, repr=False)
class FitResult:
    """The soil that makes the model match a measured window best (``fit``).

    Attributes
    ----------
    reproduced : bool
        Whether the fitted model reproduces the window (modes agree, RMS error of the contact
        force under ``reproduced_rms`` of the measured peak).
    verdict : str
        The same in words.
    estimates : list of Estimate
        The fitted parameters, in the order asked for.
    correlation : numpy.ndarray
        Correlation matrix of the estimates (order of ``estimates``).
    phase_offset_rad : float
        The exciter-angle offset used (fitted when ``"phase"`` was asked for), rad.
    noise_inflation : float
        Factor applied to the standard errors for correlated residuals.
    starts : int
        Starts of the search.
    evaluations : int
        Model evaluations, all starts.
    samples : int
        Measured samples fitted.
    params : dict
        The fitted model's parameters.
    comparison : Comparison
        The fitted model against the window.
    scenario : Scenario
        A ``Scenario`` of the fitted parameters (for ``classify``, ``simulate``,
        ``classify_map``).
    """

    reproduced: bool
    verdict: str
    estimates: List[Estimate]
    correlation: FloatArray
    phase_offset_rad: float
    noise_inflation: float
    starts: int
    evaluations: int
    samples: int
    params: Params
    comparison: Comparison
    scenario: "Scenario"

    @classmethod
    def _from_native(cls, d: Mapping[str, Any]) -> "FitResult":
        estimates = [Estimate(name=e["name"], unit=e["unit"], start=float(e["start"]),
                              value=float(e["value"]), std_error=float(e["std_error"]),
                              at_bound=bool(e["at_bound"]))
                     for e in d["estimates"]]
        return cls(
            reproduced=bool(d["reproduced"]), verdict=str(d["verdict"]), estimates=estimates,
            correlation=np.asarray(d["correlation"], dtype=np.float64),
            phase_offset_rad=float(d["phase_offset_rad"]),
            noise_inflation=float(d["noise_inflation"]),
            starts=len(d["starts"]),
            evaluations=int(d["evaluations"]), samples=int(d["samples"]),
            params=d["params"],
            comparison=Comparison._from_native(d["comparison"]),
            scenario=d["scenario"],
        )

    def to_dataframe(self) -> DataFrame:
        """The estimates as a ``pandas.DataFrame``, one row per parameter.

        Returns
        -------
        pandas.DataFrame
            Indexed by ``name``: ``unit``, ``start``, ``value``, ``std_error``, ``at_bound``.

        Raises
        ------
        ImportError
            When pandas is not installed.
        """
        pd = pandas_module()
        return pd.DataFrame([dataclasses.asdict(e) for e in self.estimates],
                            columns=[f.name for f in dataclasses.fields(Estimate)]).set_index("name")

    def __repr__(self) -> str:
        values = ", ".join(f"{e.name} = {e.value:.4g} {e.unit}" for e in self.estimates)
        return f"<FitResult {'reproduced' if self.reproduced else 'not reproduced'}: {values}>"


@dataclass(frozen=True, repr=False)
class Forces:
    """The exciter and soil forces reconstructed from a recording (``forces``).

    Attributes
    ----------
    series : dict of str to numpy.ndarray
        One float64 array per signal, NaN in gaps: ``t_s``, ``exciter_freq_hz``,
        ``exciter_angle_rad``, ``exciter_force_n`` (``F_ex``), ``exciter_force_x_n``,
        ``contact_force_n`` (``F_b``), ``load_cell_force_n``, ``plate_accel_m_s2``,
        ``frame_accel_m_s2`` (down), ``pitch_accel_rad_s2``, ``roll_accel_rad_s2``.
    units : dict of str to str
        Signal name -> unit.
    rotation : str
        The shaft's sense of rotation, ``"increasing"`` or ``"decreasing"``.
    offset_deg : float
        The proximity ring offset used, degrees.
    calibration : dict or None
        The offset's calibration (``offset_deg``, ``flight_fraction``, ``amplitude_ratio``,
        ``residual_rms_n``), ``None`` when the offset was given.
    pulses : int
        Proximity pulses used.
    pulse_events : list of dict
        Missing, doubled or irregular pulses: ``t_s``, ``kind``, ``sensor``.
    thresholds_v : list of float
        The pulse detection threshold of each proximity sensor, V.
    """

    series: Dict[str, FloatArray]
    units: Dict[str, str]
    rotation: str
    offset_deg: float
    calibration: Optional[Dict[str, float]]
    pulses: int
    pulse_events: List[Dict[str, Union[float, str]]]
    thresholds_v: List[float]

    @classmethod
    def _from_native(cls, d: Mapping[str, Any]) -> "Forces":
        series, units = renamed(d["series"], d["units"], FORCES_SERIES)
        ex = d["exciter"]
        return cls(series={k: np.asarray(v, dtype=np.float64) for k, v in series.items()}, units=units, rotation=ex["rotation"],
                   offset_deg=float(ex["offset_deg"]), calibration=ex["calibration"],
                   pulses=int(ex["pulses"]), pulse_events=list(ex["pulse_events"]),
                   thresholds_v=list(ex["thresholds_v"]))

    def to_dataframe(self) -> DataFrame:
        """The signals as a ``pandas.DataFrame`` indexed by ``t_s``.

        Returns
        -------
        pandas.DataFrame
            One column per signal of ``series``.

        Raises
        ------
        ImportError
            When pandas is not installed.
        """
        return pandas_module().DataFrame(self.series).set_index("t_s")

    def __repr__(self) -> str:
        t = self.series["t_s"]
        f = self.series.get("exciter_freq_hz")
        freq = ""
        if f is not None and np.isfinite(f).any():
            freq = f", exciter {np.nanmin(f):.1f}..{np.nanmax(f):.1f} Hz"
        return (f"<Forces: {len(t)} samples over {t[0]:.3f}..{t[-1]:.3f} s{freq}, "
                f"ring offset {self.offset_deg:.1f} deg>")
