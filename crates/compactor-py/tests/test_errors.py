"""Bad input to every entry point: a Python exception carrying the library's message (file,
key, line and the expected value), never a crash of the interpreter."""

import pathlib
import sys

import pytest

import compactor

LAYOUT_CSV = """\
source = "csv"
[csv]
delimiter = ";"
decimal = ","
units_row = 2
time_column = "t"
[machine]
scenario = "frame1"
[[accelerometer]]
name = "A"
part = "plate"
x_m = 0.3
vertical = { column = "A" }
[[accelerometer]]
name = "B"
part = "plate"
x_m = -0.3
y_m = 0.2
vertical = { column = "B" }
[[accelerometer]]
name = "C"
part = "plate"
x_m = -0.3
y_m = -0.2
vertical = { column = "C" }
[[accelerometer]]
name = "F"
part = "frame"
x_m = 0.0
vertical = { column = "F" }
[proximity]
offset_deg = 0.0
sensors = [{ name = "P", angle_deg = 90.0, column = "P" }]
"""


@pytest.fixture
def tiny(tmp_path):
    """A layout and a 3-row CSV export whose third data row has `x` in column B (line 5)."""
    layout = tmp_path / "tiny.toml"
    layout.write_text(LAYOUT_CSV)
    good = "t;A;B;C;F;P\ns;g;g;g;g;V\n0,0;1,0;1,0;1,0;1,0;0,5\n0,5;1,5;1,0;1,0;1,0;0,5\n"
    rec = tmp_path / "tiny.csv"
    rec.write_text(good)
    bad = tmp_path / "bad.csv"
    bad.write_text(good + "1,0;1,0;x;1,0;1,0;0,5\n")
    return layout, rec, bad


def test_scenario_errors_name_the_name_the_key_and_the_file(tmp_path):
    with pytest.raises(compactor.ScenarioError, match=r"no bundled scenario `frame9`.*frame1, frame2"):
        compactor.Scenario("frame9")
    with pytest.raises(compactor.ScenarioError, match=r"soil\.stiffness_n_per_m = -1: expected a finite value > 0"):
        compactor.Scenario("frame1", {"k_e": -1})
    with pytest.raises(compactor.ScenarioError, match=r"unknown field `bogus`"):
        compactor.Scenario("frame1", {"soil.bogus": 1})
    broken = tmp_path / "mine.toml"
    broken.write_text('name = "mine"\n[machine\nframe_mass_kg = 1\n')
    with pytest.raises(compactor.ScenarioError, match=r"mine\.toml: .*line 2"):
        compactor.Scenario(broken)
    # A value out of range in a file: named by file, line and key.
    frame3 = (pathlib.Path(__file__).parents[3] / "scenarios" / "frame3.toml").read_text()
    lines = frame3.replace("plate_mass_kg = 295.0", "plate_mass_kg = -295.0").splitlines()
    line = 1 + next(i for i, l in enumerate(lines) if l.startswith("plate_mass_kg"))
    out_of_range = tmp_path / "plate.toml"
    out_of_range.write_text("\n".join(lines) + "\n")
    with pytest.raises(compactor.ScenarioError, match=rf"plate\.toml:{line}: machine\.plate_mass_kg = -295: expected a finite value > 0"):
        compactor.Scenario(out_of_range)
    with pytest.raises(compactor.ScenarioError, match=r"nope\.toml: cannot read the scenario file"):
        compactor.Scenario(tmp_path / "nope.toml")
    with pytest.raises(TypeError, match=r"overrides\[\"m_a\"\]: expected a float, int, bool or str"):
        compactor.Scenario("frame1", {"m_a": [1, 2]})
    assert issubclass(compactor.ScenarioError, compactor.CompactorError)


def test_the_phase_reads_in_degrees_as_it_is_given():
    s = compactor.Scenario("frame1", {"phi0": 37})
    assert "phase_rad" not in s.params["exciter"]
    assert s.params["exciter"]["phase_deg"] == pytest.approx(37)


def test_a_likely_unit_slip_warns_and_is_used_as_given():
    with pytest.warns(UserWarning, match=r"machine\.eccentric_mass_kg = 20000: .*\(is it in g\?\)"):
        s = compactor.Scenario("frame1", {"m_e": 20000})
    assert s.params["machine"]["eccentric_mass_kg"] == 20000
    assert len(s.suspect_units) == 1 and "is it in g?" in s.suspect_units[0]
    with pytest.warns(UserWarning, match=r"rad/s"):
        s.with_overrides({"m_e": 20, "f": 314.16})
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert compactor.Scenario("frame2").suspect_units == []


def test_a_scenario_from_a_failed_fit_warns(tmp_path):
    import pathlib

    text = (pathlib.Path(__file__).parents[3] / "scenarios" / "frame1.toml").read_text()
    failed = tmp_path / "fitted.toml"
    failed.write_text("fit_reproduced = false\n" + text)
    with pytest.warns(UserWarning, match=r"fitted\.toml: its parameters come from a fit that did not reproduce"):
        compactor.Scenario(failed)
    good = tmp_path / "good.toml"
    good.write_text("fit_reproduced = true\n" + text)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        compactor.Scenario(good)


def test_a_map_axis_value_that_looks_like_a_unit_slip_warns_before_any_cell():
    import warnings

    with warnings.catch_warnings():
        # Fatal here, so no cell is computed: the warning comes before the map.
        warnings.simplefilter("error")
        with pytest.raises(
            UserWarning,
            match=r"^map: freq_hz = 300: exciter\.freq_hz = 300: expected an exciter frequency up to 250 Hz .*rad/s.* \(and 1 more value of the axis\); the map is computed with the values as given$",
        ):
            compactor.classify_map("frame1", {"freq_hz": [45, 300, 314.16]})
        with pytest.raises(
            UserWarning,
            match=r"^map: hold_down_n = 2000000: a hold-down force of 2000000 N is m_a = 203874 kg: expected a hold-down mass up to 100 000 kg; ",
        ):
            compactor.classify_map("frame1", {"hold_down_n": [1000, 2e6], "freq_hz": 45})
        with pytest.raises(UserWarning, match=r"^map: k_e_n_per_m = 60000: soil\.stiffness_n_per_m = 60000: .*kN/m"):
            compactor.classify_map("frame1", {"k_e_n_per_m": 6e4, "freq_hz": 45})
        # The values that are mapped do not warn.
        out = compactor.classify_map("frame1", {"m_a_kg": [0, 3000], "freq_hz": [30, 60]})
        assert len(out.columns["mode"]) == 4


def test_simulate_errors():
    with pytest.raises(ValueError, match="periods = 0"):
        compactor.simulate("frame1", periods=0)
    with pytest.raises(ValueError, match="dt_s = -1"):
        compactor.simulate("frame1", dt_s=-1.0)
    # The integrator's step budget: the error carries the time where it gave up.
    with pytest.raises(compactor.SimulationError, match=r"simulating `frame1`: step limit of 50 reached at t = [0-9.]+ s"):
        compactor.simulate("frame1", periods=10, max_steps=50)


def test_classify_errors_and_a_failed_cell():
    with pytest.raises(ValueError, match="max_periods = 50 is not above transient = 100"):
        compactor.classify("frame1", max_periods=50)
    with pytest.raises(ValueError, match="p_max = 0"):
        compactor.classify("frame1", p_max=0)
    with pytest.raises(TypeError, match="scenario: expected a Scenario"):
        compactor.classify(42)
    # A run that cannot be integrated raises, with the core's message (in a map it is a
    # failed cell with that error).
    stiff = compactor.Scenario("frame1", {"k_e": 1e12, "c_e": 1e4})
    with pytest.raises(compactor.ClassifyError, match=r"step budget of 100 steps per exciter period .* exhausted in period 0") as e:
        compactor.classify(stiff, max_steps_per_period=100)
    assert isinstance(e.value, compactor.SimulationError)
    m = compactor.classify_map(stiff, {"freq_hz": 51}, max_steps_per_period=100)
    assert m.columns["mode"][0] == "failed" and m.columns["error"][0] == str(e.value)


def test_map_errors():
    with pytest.raises(ValueError, match=r'axes\["freq_hz"\]: empty'):
        compactor.classify_map("frame1", {"freq_hz": []})
    with pytest.raises(ValueError, match=r"axes: empty"):
        compactor.classify_map("frame1", {})
    with pytest.raises(ValueError, match=r'axes\["freq_hz"\]\[1\] = NaN: expected a finite number'):
        compactor.classify_map("frame1", {"freq_hz": [40, float("nan")]})
    with pytest.raises(ValueError, match="threads = 0"):
        compactor.classify_map("frame1", {"freq_hz": [40]}, threads=0)
    with pytest.raises(ValueError, match=r"`m_a_kg` and `hold_down_n` set the same scenario value \(load\.added_mass_kg\)"):
        compactor.classify_map("frame1", {"m_a_kg": [0], "hold_down_n": [0]})
    with pytest.raises(ValueError, match=r"`f` and `freq_hz` set the same"):
        compactor.classify_map("frame1", {"f": [40], "freq_hz": [45]})
    # Any other name is a scenario key: an unknown one is refused before any cell runs.
    with pytest.raises(ValueError, match=r'axes\["k_x"\]: .*k_x'):
        compactor.classify_map("frame1", {"k_x": [1]})
    with pytest.raises(TypeError, match=r'axes\["freq_hz"\]: expected a number or a sequence'):
        compactor.classify_map("frame1", {"freq_hz": "fast"})
    with pytest.raises(TypeError, match="axes: expected a dict"):
        compactor.classify_map("frame1", [("freq_hz", 40)])
    # A cell whose parameters are invalid fails in its row, not the map.
    m = compactor.classify_map("frame1", {"m_a_kg": [-5, 250], "freq_hz": [51]})
    assert list(m.columns["mode"]) == ["failed", "double_jump"]
    assert "load.added_mass_kg" in m.columns["error"][0]
    assert m.columns["error"][1] is None
    assert m.counts["failed"] == 1


def test_read_recording_errors_name_the_file_and_line(tiny, tmp_path):
    layout, rec, bad = tiny
    with pytest.raises(compactor.RecordingError, match=r"bad\.csv:5: column `B`.*`x` is not a number"):
        compactor.read_recording(bad, layout)
    with pytest.raises(compactor.RecordingError, match=r"missing\.csv"):
        compactor.read_recording(tmp_path / "missing.csv", layout)
    wrong = tmp_path / "wrong.toml"
    wrong.write_text(LAYOUT_CSV.replace('part = "frame"', 'part = "roof"'))
    with pytest.raises(compactor.RecordingError, match=r"(?s)wrong\.toml: .*line 28.*unknown variant `roof`"):
        compactor.read_recording(rec, wrong)
    with pytest.raises(ValueError, match=r"window = \(2.0, 1.0\)"):
        compactor.read_recording(rec, layout, window=(2.0, 1.0))


def test_forces_error_on_a_recording_without_pulses(tiny):
    layout, rec, _ = tiny
    r = compactor.read_recording(rec, layout)
    with pytest.raises(compactor.RecordingError, match=r"reconstructing the forces of `.*tiny\.csv`"):
        compactor.forces(r)
    with pytest.raises(TypeError):
        compactor.forces("tiny.csv")


def test_compare_error_on_a_window_outside_the_recording(synthetic):
    rec, layout = synthetic
    with pytest.raises(compactor.RecordingError,
                       match=r"rec\.csv: column `\w+`: 0 samples in the window 7\.\.7\.3 s.*spans t = 0 \.\. 5\.99"):
        compactor.compare(rec, layout, window=(7.0, 7.3))
    with pytest.raises(TypeError, match="layout: missing"):
        compactor.compare(rec, window=(5.0, 5.3))


def test_fit_errors(synthetic):
    rec, layout = synthetic
    with pytest.raises(ValueError, match="unknown parameter `k_x`"):
        compactor.fit(rec, layout, window=(5.0, 5.4), params=["k_x"])
    with pytest.raises(ValueError, match="starts = 0"):
        compactor.fit(rec, layout, window=(5.0, 5.4), starts=0)
    # An elastic soil has no plastic spring to fit: the core says so, naming k_p.
    with pytest.raises(compactor.SimulationError, match="k_p"):
        compactor.fit(rec, layout, window=(5.0, 5.4), scenario=compactor.Scenario("frame1", {"k_p": float("inf")}))


def test_to_dataframe_without_pandas_says_how_to_get_it(monkeypatch):
    m = compactor.classify_map("frame3", {"freq_hz": [35]})
    monkeypatch.setitem(sys.modules, "pandas", None)  # `import pandas` now fails
    with pytest.raises(ImportError, match=r"to_dataframe\(\) needs pandas: pip install pandas"):
        m.to_dataframe()


def test_a_recording_without_pandas_says_how_to_get_it(tiny, monkeypatch):
    layout, rec, _ = tiny
    r = compactor.read_recording(rec, layout)
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r"to_dataframe\(\) needs pandas: pip install pandas"):
        r.to_dataframe()
