"""The package's functions: arguments to the native module, its dicts into result classes."""

from __future__ import annotations

import os
import pathlib
from typing import Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import _compactor
from ._compactor import ClassifyError, Recording, Scenario
from ._field import Comparison, FitResult, Forces
from ._results import MapResult, SimulationResult, SteadyState

PathLike = Union[str, "os.PathLike[str]"]
ScenarioArg = Union[Scenario, PathLike, None]
AxisValues = Union[float, Sequence[float], npt.NDArray[np.floating]]


def simulate(
    scenario: ScenarioArg = None,
    *,
    periods: int = 200,
    dt_s: Optional[float] = None,
    record_last: Optional[int] = None,
    rtol: Optional[float] = None,
    max_steps: Optional[int] = None,
    samples_per_step: int = 0,
) -> SimulationResult:
    """Simulates the machine from its static equilibrium for a number of exciter periods.

    Parameters
    ----------
    scenario : Scenario or str or os.PathLike, optional
        The machine and soil: a ``Scenario``, a bundled name or a path; default ``"frame1"``.
    periods : int
        Exciter periods to simulate (at least 1).
    dt_s : float, optional
        Output interval, s; default the exciter period / 100. Events are recorded too.
    record_last : int, optional
        Periods recorded, the last ones; default all, at most 1000.
    rtol : float, optional
        The integrator's relative tolerance, 1e-13 to 1e-4; default 1e-8.
    max_steps : int, optional
        The integrator's step budget; default 5e7.
    samples_per_step : int
        Interior points of each step at which the per-period extremes are sampled besides step
        ends and events (0 to 1000; at 64 the amplitudes are converged to about 2e-7).

    Returns
    -------
    SimulationResult
        The time series, events and per-period figures.

    Raises
    ------
    SimulationError
        When the run fails (the step budget, a diverging state), saying when.
    ValueError
        For an argument out of range, more than 5e6 rows to record, or a scenario on the rocking
        model (its edges' channels are ``compactor simulate --model rocking``'s).

    Examples
    --------
    >>> r = simulate("frame1", periods=50, record_last=2)
    >>> len(r.periods["index"]), r.units["contact_force_n"]
    (2, 'N')
    """
    return SimulationResult._from_native(_compactor.simulate(
        scenario, periods=periods, dt_s=dt_s, record_last=record_last, rtol=rtol,
        max_steps=max_steps, samples_per_step=samples_per_step))


def classify(
    scenario: ScenarioArg = None,
    *,
    rtol: Optional[float] = None,
    max_steps_per_period: Optional[int] = None,
    max_periods: Optional[int] = None,
    transient: Optional[int] = None,
    p_max: Optional[int] = None,
) -> SteadyState:
    """Classifies the steady state the machine reaches from rest (one cell of a map).

    The settings are those of ``compactor map``. The scenario's model runs: the vertical one, or
    the rocking plate where the scenario says ``model = "rocking"`` (``{"model": "rocking"}`` as
    an override).

    Parameters
    ----------
    scenario : Scenario or str or os.PathLike, optional
        The machine and soil; default ``"frame1"``.
    rtol : float, optional
        The integrator's relative tolerance; default 1e-8.
    max_steps_per_period : int, optional
        Step budget per exciter period (at least 100); default 100000.
    max_periods : int, optional
        Most exciter periods to run; default 2000.
    transient : int, optional
        Periods dropped before the classification looks; default 100.
    p_max : int, optional
        Largest period looked for, 1 to 1000; default 32.

    Returns
    -------
    SteadyState
        The mode and the figures.

    Raises
    ------
    ClassifyError
        When the run fails (the core's message: the step limit, a diverging state, ...).
    ValueError
        For settings out of range.

    Examples
    --------
    >>> classify(Scenario("frame3", {"m_a": 1000})).mode
    'periodic_loss_of_contact'
    """
    figures = _compactor.classify(
        scenario, rtol=rtol, max_steps_per_period=max_steps_per_period,
        max_periods=max_periods, transient=transient, p_max=p_max)
    state = SteadyState._from_native(figures)
    if state.mode == "failed":
        raise ClassifyError(state.error or "the classification failed")
    return state


def classify_map(
    scenario: ScenarioArg,
    axes: Mapping[str, AxisValues],
    *,
    threads: Optional[int] = None,
    rtol: Optional[float] = None,
    max_steps_per_period: Optional[int] = None,
    max_periods: Optional[int] = None,
    transient: Optional[int] = None,
    p_max: Optional[int] = None,
) -> MapResult:
    """Classifies every cell of a grid: a mode map.

    The cells are those of ``compactor map`` for the same axes and settings, on any number of
    threads; they are returned in C order over ``axes`` (the last axis varies fastest).

    Parameters
    ----------
    scenario : Scenario or str or os.PathLike or None
        The machine and soil every cell starts from (``None``: ``"frame1"``).
    axes : dict of str to array_like
        Axis name -> its values (a number or a 1-D sequence), outermost first. A name is one
        of the map's quantities, named as ``map.csv``'s columns: ``freq_hz`` (exciter
        frequency, Hz), ``m_a_kg`` (static load, kg), ``hold_down_n`` (the load as a force,
        N), ``k_e_n_per_m`` (soil stiffness, N/m, with ``k_p`` keeping its ratio to ``k_e``
        and ``c_e`` going as its square root, as ``compactor map --soil-stiffness``), ``e_m``
        (eccentricity, m); or a scenario key that one of them sets, such as ``"f"``,
        ``"m_a"``, ``"k_e"`` (``k_e`` alone) or ``"exciter.freq_hz"``, named by its dotted key.
    threads : int, optional
        Worker threads; default one per core.
    rtol : float, optional
        As in ``classify``.
    max_steps_per_period : int, optional
        As in ``classify``.
    max_periods : int, optional
        As in ``classify``.
    transient : int, optional
        As in ``classify``.
    p_max : int, optional
        As in ``classify``.

    Returns
    -------
    MapResult
        One steady state per cell; a cell that fails is a ``"failed"`` row with its
        ``error``, not an exception.

    Raises
    ------
    ValueError
        For an unknown axis, two axes setting the same value, an empty or non-finite axis, or
        settings out of range.
    KeyboardInterrupt
        On Ctrl-C, within 256 cells.

    Warns
    -----
    UserWarning
        Before any cell, for axis values that look like a unit slip (``freq_hz=300``: an
        angular frequency?); they are computed as given.

    Examples
    --------
    >>> m = classify_map("frame1", {"m_a_kg": [0, 350], "freq_hz": [40, 51, 55]})
    >>> m.shape
    (2, 3)
    >>> m.grid("mode")[1, 1]
    'double_jump'
    """
    if not isinstance(axes, Mapping):
        raise TypeError(
            f"axes: expected a dict of axis name -> values such as {{\"freq_hz\": [40, 45]}}, "
            f"not {type(axes).__name__}")
    return MapResult._from_native(_compactor.classify_map(
        scenario, list(axes.items()), threads=threads, rtol=rtol,
        max_steps_per_period=max_steps_per_period, max_periods=max_periods,
        transient=transient, p_max=p_max))


def forces(
    recording: Recording,
    *,
    offset_deg: Optional[float] = None,
    lowpass_hz: Optional[float] = None,
    remove_accel_bias: bool = True,
) -> Forces:
    """Reconstructs the exciter and soil forces of a recording (docs/field-io.md).

    The shaft angle comes from the proximity pulses, the ring offset is calibrated (or
    given), then ``F_ex`` and the contact force ``F_b`` (eq. 5, with the load cell).

    Parameters
    ----------
    recording : Recording
        What ``read_recording`` read.
    offset_deg : float, optional
        The proximity ring offset, degrees; default calibrated from the signals.
    lowpass_hz : float, optional
        A zero-phase low-pass of the outputs, Hz (at least twice the exciter frequency).
    remove_accel_bias : bool
        Set each accelerometer's mean to g.

    Returns
    -------
    Forces
        The reconstructed signals and the exciter's calibration.

    Raises
    ------
    RecordingError
        When the recording has no usable pulses or channels, saying which.
    """
    return Forces._from_native(_compactor.forces(
        recording, offset_deg=offset_deg, lowpass_hz=lowpass_hz,
        remove_accel_bias=remove_accel_bias))


def compare(
    recording: Union[Recording, PathLike],
    layout: Optional[PathLike] = None,
    *,
    window: Optional[Tuple[float, float]] = None,
    scenario: ScenarioArg = None,
    offset_deg: Optional[float] = None,
    scenario_load: bool = False,
) -> Comparison:
    """Runs the model at a window's measured frequency and load and compares the forces.

    The model runs to its steady state, is aligned to the measured exciter angle, and its
    contact force is compared with the measured one (docs/compare-fit.md), as
    ``compactor compare``.

    Parameters
    ----------
    recording : Recording or str or os.PathLike
        A ``Recording``, or the path of one (then only the window and 1 s either side are
        read).
    layout : str or os.PathLike, optional
        The layout TOML of a recording given by its path.
    window : tuple of float, optional
        ``(from_s, to_s)``, 10 or more exciter periods; default the window the ``Recording``
        was read for.
    scenario : Scenario or str or os.PathLike, optional
        The model; default ``"frame1"``.
    offset_deg : float, optional
        The proximity ring offset, degrees; default calibrated.
    scenario_load : bool
        Simulate the scenario's ``m_a`` instead of the measured load.

    Returns
    -------
    Comparison
        Modes, forces and the figures of agreement.

    Raises
    ------
    RecordingError
        For a recording or window that cannot be read or reconstructed.
    SimulationError
        When the model's run fails.
    TypeError
        For a missing window or layout.

    Warns
    -----
    UserWarning
        For a scenario override of the frequency (always replaced by the measured one), or of
        ``m_a`` unless ``scenario_load``, naming the value used.
    """
    return Comparison._from_native(_compactor.compare(
        recording, layout, window=window, scenario=scenario, offset_deg=offset_deg,
        scenario_load=scenario_load))


def fit(
    recording: Union[Recording, PathLike],
    layout: Optional[PathLike] = None,
    *,
    window: Optional[Tuple[float, float]] = None,
    scenario: ScenarioArg = None,
    params: Optional[Sequence[str]] = None,
    starts: int = 4,
    bound_factor: float = 5.0,
    reproduced_rms: float = 0.1,
    offset_deg: Optional[float] = None,
    scenario_load: bool = False,
) -> FitResult:
    """Finds the soil that makes the model's contact force match a measured window best.

    Bounded Levenberg-Marquardt from several starts (docs/compare-fit.md), as
    ``compactor fit``.

    Parameters
    ----------
    recording : Recording or str or os.PathLike
        As in ``compare``.
    layout : str or os.PathLike, optional
        As in ``compare``.
    window : tuple of float, optional
        As in ``compare``.
    scenario : Scenario or str or os.PathLike, optional
        The start; default ``"frame1"``.
    params : list of str, optional
        The parameters to fit, some of ``"k_e"``, ``"c_e"``, ``"k_p"``, ``"m_a"``,
        ``"phase"`` (the exciter-angle offset); default ``["k_e", "c_e", "k_p"]``.
    starts : int
        The start and this many minus one spread around it, 1 to 64.
    bound_factor : float
        Stiffness and damping stay within this factor of their start (above 1).
    reproduced_rms : float
        The fit reproduces the window when the modes agree and the RMS error of the contact
        force is below this share of the measured peak (0 to 1).
    offset_deg : float, optional
        As in ``compare``.
    scenario_load : bool
        As in ``compare``.

    Returns
    -------
    FitResult
        The estimates, the verdict and the fitted model's comparison and scenario.

    Raises
    ------
    RecordingError
        As in ``compare``.
    SimulationError
        When the model cannot be fitted (e.g. ``k_p`` of an elastic soil).
    ValueError
        For settings out of range.

    Warns
    -----
    UserWarning
        As in ``compare``.
    """
    return FitResult._from_native(_compactor.fit(
        recording, layout, window=window, scenario=scenario,
        params=None if params is None else list(params), starts=starts,
        bound_factor=bound_factor, reproduced_rms=reproduced_rms, offset_deg=offset_deg,
        scenario_load=scenario_load))


def synthesize_recording(
    path: PathLike,
    scenario: ScenarioArg = None,
    *,
    seconds: float = 10.0,
    format: str = "csv",
    seed: int = 1,
    ideal: bool = False,
    overwrite: bool = False,
) -> Tuple[pathlib.Path, pathlib.Path]:
    """Writes a synthetic field recording and its layout, as ``compactor synth``.

    The simulator runs the scenario (after a settling time it drops) and a sensor model
    records it: accelerometers, proximity pulses and a load cell with noise, offsets and
    quantisation. The recording is written atomically, its layout beside it (``.toml``).

    Parameters
    ----------
    path : str or os.PathLike
        The recording's path; the layout goes beside it with the extension ``.toml``.
    scenario : Scenario or str or os.PathLike, optional
        What is recorded; default ``"frame1"``.
    seconds : float
        Length of the recording, s (up to 3600).
    format : {"csv", "mcap"}
        A DAQ CSV export or a ROS 2 MCAP log.
    seed : int
        Seed of the sensor noise (the same seed gives the same bytes).
    ideal : bool
        Perfect sensors: no noise, offsets, quantisation or clipping.
    overwrite : bool
        Replace an existing recording or layout at ``path``.

    Returns
    -------
    tuple of pathlib.Path
        The recording's and the layout's paths, for ``read_recording``.

    Raises
    ------
    FileExistsError
        When the recording or its layout exists and ``overwrite`` is false.
    RecordingError
        When the simulation or the writing fails.
    ValueError
        For an argument out of range.
    """
    rec, layout = _compactor.synthesize_recording(
        path, scenario, seconds=seconds, format=format, seed=seed, ideal=ideal,
        overwrite=overwrite)
    return pathlib.Path(rec), pathlib.Path(layout)
