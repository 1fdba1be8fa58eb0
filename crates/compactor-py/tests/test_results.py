"""The results as objects a data analyst reads: attributes with their units, `None` for absent
values, nullable integers, C-order maps and tidy DataFrames, errors as exceptions."""

import dataclasses
import pathlib
import re

import numpy as np
import pandas as pd
import pytest

import compactor
from compactor._tables import SIMULATION_SERIES

# A map with a chaotic cell (55 Hz, 0 kg: no period, no touchdowns), periodic loss of contact
# and double jumps, small enough to be quick: 2 loads x 3 frequencies.
LOADS, FREQS = [0.0, 350.0], [40.0, 51.0, 55.0]


@pytest.fixture(scope="module")
def small_map():
    return compactor.classify_map("frame1", {"m_a_kg": LOADS, "freq_hz": FREQS})


def test_the_steady_state_has_every_figure_as_an_attribute():
    s = compactor.classify(compactor.Scenario("frame1", {"f": 51, "m_a": 350}))
    assert isinstance(s, compactor.SteadyState)
    assert [f.name for f in dataclasses.fields(s)] == compactor.FIGURES
    assert s.mode == "double_jump"
    assert type(s.period) is int and type(s.touchdowns) is int and type(s.steps) is int
    # No text is "": a figure that is not there is None.
    assert s.note is None and s.error is None
    assert isinstance(s.multiplier_modulus, float) and s.lyapunov_per_s is None
    assert re.match(r"<SteadyState double_jump, period \d+, \d+ touchdowns?: peak force [\d.]+ kN", repr(s))


def test_the_map_is_in_c_order_so_reshape_is_right(small_map):
    m = small_map
    assert m.shape == (len(LOADS), len(FREQS))
    assert list(m.axes) == ["m_a_kg", "freq_hz"]
    assert m.units == {"m_a_kg": "kg", "freq_hz": "Hz"}
    load = m.columns["m_a_kg"].reshape(m.shape)
    freq = m.grid("freq_hz")
    for i, a in enumerate(LOADS):
        for j, f in enumerate(FREQS):
            assert (load[i, j], freq[i, j]) == (a, f)
    # A cell by its indices is the operating point's own classification.
    one = compactor.classify(compactor.Scenario("frame1", {"f": FREQS[1], "m_a": LOADS[1]}))
    assert m.cell((1, 1)) == one == m.cell(1 * len(FREQS) + 1)
    assert m.grid("mode")[1, 1] == one.mode
    assert m.grid("peak_force_n")[1, 1] == one.peak_force_n
    with pytest.raises(IndexError, match="expected a flat index from 0 to 5"):
        m.cell(6)
    with pytest.raises(IndexError, match=r"cell \(2, 0\): expected one index per axis \(m_a_kg, freq_hz\), below \(2, 3\)"):
        m.cell((2, 0))
    with pytest.raises(IndexError, match="one index per axis"):
        m.cell((1,))


def test_axes_are_scenario_keys_too():
    by_key = compactor.classify_map("frame3", {"m_a": [0, 1000], "f": [35]})
    assert list(by_key.axes) == ["load.added_mass_kg", "exciter.freq_hz"]
    by_name = compactor.classify_map("frame3", {"m_a_kg": [0, 1000], "freq_hz": [35]})
    for a, b in zip(by_key.columns.values(), by_name.columns.values()):
        np.testing.assert_array_equal(a, b)
    # `e` (eccentricity) is an axis the map of the CLI has no flag for.
    e = compactor.classify_map("frame3", {"e": [0.02, 0.03]})
    assert e.units == {"machine.eccentricity_m": "m"} and e.shape == (2,)


def test_an_axis_over_any_scenario_key_is_that_key_set_in_each_cell():
    # The frame's mass has no standard axis: each cell is the scenario with the key set.
    m = compactor.classify_map("frame1", {"m_f": [300, 450], "f": [45, 51]})
    assert list(m.axes) == ["machine.frame_mass_kg", "exciter.freq_hz"]
    for i, m_f in enumerate([300, 450]):
        for j, f in enumerate([45, 51]):
            alone = compactor.classify(compactor.Scenario("frame1", {"m_f": m_f, "f": f}))
            cell = m.cell((i, j))
            assert (cell.mode, cell.period) == (alone.mode, alone.period)
            assert cell.peak_force_n == alone.peak_force_n


def test_integer_columns_are_integers_with_missing_values(small_map):
    m = small_map
    period = m.columns["period"]
    assert period.dtype == np.int64 and isinstance(period, np.ma.MaskedArray)
    chaotic = list(m.columns["mode"]).index("chaotic")
    assert period.mask[chaotic] and not period.mask.all()
    assert m.cell(chaotic).period is None
    assert m.columns["steps"].dtype == np.int64 and not m.columns["steps"].mask.any()
    assert m.columns["error"].tolist() == [None] * 6


def test_the_map_as_a_tidy_dataframe(small_map):
    df = small_map.to_dataframe()
    assert isinstance(df.index, pd.MultiIndex) and list(df.index.names) == ["m_a_kg", "freq_hz"]
    assert df.loc[(350.0, 51.0), "mode"] == "double_jump"
    assert df["period"].dtype == "Int64" and df["touchdowns"].dtype == "Int64"
    assert df["period"].isna().sum() == 1 and df["steps"].dtype == "Int64"
    assert list(df["mode"].cat.categories) == compactor.MODES
    assert df["error"].isna().all()
    # The grid as a pivot table, loads down and frequencies across.
    table = df["peak_force_n"].unstack("freq_hz")
    assert table.shape == small_map.shape
    np.testing.assert_array_equal(table.to_numpy(), small_map.grid("peak_force_n"))
    flat = small_map.to_dataframe(index=False)
    assert list(flat.columns[:2]) == ["m_a_kg", "freq_hz"]


def test_simulation_names_carry_their_units():
    r = compactor.simulate("frame1", periods=20, record_last=2)
    assert isinstance(r, compactor.SimulationResult)
    # Every channel of the simulator is in the table of SI names (none fell back).
    assert set(r.series) == set(SIMULATION_SERIES.values())
    assert "contact_force_n" in r.series and "F_b" not in r.series
    assert r.units["contact_force_n"] == "N" and r.units["z1_m"] == "m"
    assert r.series["phase"].dtype == np.int8
    assert set(r.events["from_phase"]) <= set(compactor.PHASES)
    df = r.to_dataframe()
    assert df.index.name == "t_s" and list(df["phase"].cat.categories) == list(compactor.PHASES)
    assert len(r.to_dataframe("periods")) == 2
    assert len(r.to_dataframe("events")) == len(r.events["t_s"])
    with pytest.raises(ValueError, match="table = 'x'"):
        r.to_dataframe("x")
    assert repr(r).startswith("<SimulationResult frame1: ")


def test_the_namespace_is_the_api():
    names = dir(compactor)
    assert sorted(names) == sorted(compactor.__all__)
    for private in ("Any", "Dict", "importlib", "_api", "_results", "_compactor", "np"):
        assert private not in names
    for name in compactor.__all__:
        assert hasattr(compactor, name), name


def test_mode_colours_are_the_clis(root):
    """Copied from the CLI's palette: the same colour per mode in both front ends."""
    src = (root / "crates" / "compactor-cli" / "src" / "plot" / "categorical.rs").read_text()
    cli = {re.sub(r"(?<!^)(?=[A-Z])", "_", variant).lower(): hex_.upper()
           for variant, hex_ in re.findall(r"Mode::(\w+) => Rgb::hex\(0x([0-9A-Fa-f]{6})\)", src)}
    default = re.search(r"_ => Rgb::hex\(0x([0-9A-Fa-f]{6})\)", src).group(1).upper()
    assert len(cli) >= 8, "the CLI's palette moved: update this test and MODE_COLORS"
    want = {m: cli.get(m, default) for m in compactor.MODES}
    assert {m: c[1:].upper() for m, c in compactor.MODE_COLORS.items()} == want


def test_classify_runs_the_scenarios_model_and_simulate_refuses_the_rocking_one():
    """A rocking scenario is classified on the rocking model, never silently on the vertical one:
    with the exciter on the plate's mass centre (x_e = h_e = 0) the pitch stays zero and the cell
    is the vertical model's, with the default lever arms the plate tilts and strikes harder at
    one edge than the centred plate does on both (its total force differs). simulate, whose
    result has no edge channels, refuses it."""
    base = {"f": 35, "m_a": 1000}
    vertical = compactor.classify(compactor.Scenario("frame3", base))
    centred = compactor.classify(compactor.Scenario(
        "frame3", {**base, "model": "rocking", "rocking.x_e": 0.0, "rocking.h_e": 0.0}))
    tilted = compactor.classify(compactor.Scenario("frame3", {**base, "model": "rocking"}))
    assert centred.mode == vertical.mode == tilted.mode == "periodic_loss_of_contact"
    assert abs(centred.peak_force_n - vertical.peak_force_n) <= 1e-8 * vertical.peak_force_n
    assert abs(tilted.peak_force_n - vertical.peak_force_n) > 1e-3 * vertical.peak_force_n
    with pytest.raises(ValueError, match="rocking model"):
        compactor.simulate(compactor.Scenario("frame3", {"model": "rocking"}), periods=2)
