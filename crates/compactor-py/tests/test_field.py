"""Field recordings through the module: a synthetic recording of frame 1 at 51 Hz with 250 kg
(the README's worked example) read, reconstructed, compared and fitted."""

import math
import re
import warnings

import numpy as np
import pytest

import compactor

# Table 1's frame 1, the soil the recording was made with.
K_E, C_E, K_P = 5.7e7, 2.3e5, 3.2e8


def test_read_recording_gives_the_signals_in_si_units(synthetic):
    rec_path, layout = synthetic
    rec = compactor.read_recording(rec_path, layout)
    s = rec.signals
    assert rec.origin.endswith("rec.csv")
    t = s["t_s"]
    assert t[0] < 0.01 and t[-1] > 5.99
    assert rec.dt_s == pytest.approx(np.median(np.diff(t)), rel=1e-6)
    assert all(len(v) == len(t) for v in s.values())
    assert set(s) == set(rec.units)
    # A plate accelerometer (m/s^2, down positive in the model, up in the sensor): its mean is g.
    up = [k for k in s if k.endswith(".up")]
    assert len(up) >= 4
    assert np.nanmean(s[up[0]]) == pytest.approx(9.81, rel=0.05)
    df = rec.to_dataframe()
    assert df.index.name == "t_s" and list(df.columns) == [k for k in s if k != "t_s"]
    np.testing.assert_array_equal(df[up[0]].to_numpy(), s[up[0]])
    # A window read holds only the window and 1 s either side.
    part = compactor.read_recording(rec_path, layout, window=(3.0, 3.5)).signals["t_s"]
    assert part[0] == pytest.approx(2.0, abs=0.01) and part[-1] == pytest.approx(4.5, abs=0.01)


def test_forces_reconstructs_the_simulated_soil_force(synthetic):
    rec_path, layout = synthetic
    f = compactor.forces(compactor.read_recording(rec_path, layout))
    s = f.series
    late = s["t_s"] > 3.0
    assert np.nanmedian(s["exciter_freq_hz"][late]) == pytest.approx(51.0, abs=0.05)
    sim = compactor.simulate(compactor.Scenario("frame1", {"m_a": 250}), periods=300, record_last=20)
    # README: 153.9 kN measured against the model's 154.6 kN, the F_b spike of the double jump.
    assert np.nanmax(s["contact_force_n"][late]) == pytest.approx(
        np.max(sim.series["contact_force_n"]), rel=0.03)
    assert f.units["contact_force_n"] == "N"
    assert f.pulses > 1000
    assert f.calibration is not None
    # Every signal's name carries its unit: the table knows every channel field-io makes.
    from compactor._tables import FORCES_SERIES
    assert set(s) == set(FORCES_SERIES.values())
    df = f.to_dataframe()
    assert df.index.name == "t_s" and len(df) == len(s["t_s"])


def test_compare_with_a_guessed_soil(synthetic):
    rec_path, layout = synthetic
    c = compactor.compare(rec_path, layout, window=(5.0, 5.3),
                          scenario=compactor.Scenario("frame1", {"k_e": 8.5e7}))
    # README: mode right (double jump both), peak 7.7 % high, 10.5 % RMS off.
    assert c.modes_equal and c.sim.mode == c.field_mode == "double_jump"
    a = c.agreement
    assert 0.03 < a["peak_error_rel"] < 0.15
    assert 0.05 < a["rms_error_rel"] < 0.2
    n = len(c.measured["t_s"])
    assert isinstance(c.simulated["contact_force_n"], np.ndarray)
    assert len(c.simulated["contact_force_n"]) == n
    assert c.params["soil"]["stiffness_n_per_m"] == 8.5e7
    df = c.to_dataframe()
    assert list(df.columns[:2]) == ["measured_contact_force_n", "simulated_contact_force_n"]
    assert len(df) == n


def test_compare_and_fit_refuse_a_rocking_scenario(synthetic):
    """compare and fit run the vertical model here: a rocking scenario is refused, never
    compared or fitted as the vertical model while the result says rocking."""
    rec_path, layout = synthetic
    rocking = compactor.Scenario("frame1", {"model": "rocking"})
    with pytest.raises(ValueError, match="compactor compare --model rocking"):
        compactor.compare(rec_path, layout, window=(5.0, 5.3), scenario=rocking)
    with pytest.raises(ValueError, match="compactor fit --model rocking"):
        compactor.fit(rec_path, layout, window=(5.0, 5.4), scenario=rocking)


def test_fit_recovers_the_soil_of_the_recording(synthetic):
    rec_path, layout = synthetic
    r = compactor.fit(rec_path, layout, window=(5.0, 5.4),
                      scenario=compactor.Scenario("frame1", {"k_e": 8.5e7}))
    assert r.reproduced, r.verdict
    est = {e.name: e for e in r.estimates}
    assert est["k_e"].start == 8.5e7
    # README: +0.8 %, -0.4 %, +0.2 % from a start 50 % too stiff.
    for name, truth in [("k_e", K_E), ("c_e", C_E), ("k_p", K_P)]:
        assert est[name].value == pytest.approx(truth, rel=0.03), name
        assert 0 < est[name].std_error < 0.05 * truth
    assert r.comparison.agreement["rms_error_rel"] < 0.02
    fitted = r.scenario
    assert fitted.params["soil"]["stiffness_n_per_m"] == est["k_e"].value
    assert compactor.classify(fitted).mode == "double_jump"
    df = r.to_dataframe()
    assert list(df.index) == ["k_e", "c_e", "k_p"] and df.loc["k_e", "value"] == est["k_e"].value
    assert r.correlation.shape == (3, 3)
    with pytest.raises(compactor.ScenarioError, match="fitted"):
        fitted.with_overrides({"m_a": 100})


def test_a_recording_object_serves_compare_too(synthetic):
    rec_path, layout = synthetic
    rec = compactor.read_recording(rec_path, layout, window=(5.0, 5.3))
    assert rec.window == (5.0, 5.3)
    # A Recording read for a window is compared over it (the README's call).
    c = compactor.compare(rec, scenario="frame1")
    # Read over the same stretch as compare reads it by path: the same comparison.
    by_path = compactor.compare(rec_path, layout, window=(5.0, 5.3), scenario="frame1")
    assert c.agreement == by_path.agreement
    assert math.isfinite(c.agreement["correlation"]) and c.agreement["correlation"] > 0.9
    with pytest.raises(TypeError, match=r"window: missing"):
        compactor.compare(compactor.read_recording(rec_path, layout), scenario="frame1")


def test_the_impact_offset_is_in_seconds(synthetic):
    rec_path, layout = synthetic
    raw = compactor._compactor.compare(rec_path, layout, window=(5.0, 5.3))
    c = compactor.compare(rec_path, layout, window=(5.0, 5.3))
    assert "impact_offset_ms" not in c.agreement
    ms = raw["agreement"]["impact_offset_ms"]
    assert ms is not None and c.agreement["impact_offset_s"] == pytest.approx(ms / 1000.0)
    assert abs(c.agreement["impact_offset_s"]) < 0.5 / 51


def test_compare_and_fit_warn_of_the_scenario_values_they_replace(synthetic):
    """The CLI refuses `compare --freq` and warns of a replaced `--m-a`; a `Scenario` made with
    such overrides says so too, rather than be run at other values without a word."""
    rec_path, layout = synthetic
    s = compactor.Scenario("frame1", {"k_e": 8.5e7, "m_a": 1500, "f": 35})
    with pytest.warns(UserWarning) as caught:
        c = compactor.compare(rec_path, layout, window=(5.0, 5.3), scenario=s)
    texts = [str(w.message) for w in caught]
    assert len(texts) == 2, texts
    both = " ".join(texts)
    assert re.search(r"compare: the scenario's override `f=35(\.0)?` is not used: .* 51(\.\d+)? Hz", both)
    # The load cell's mean over the window: 250 kg and its noise.
    m_a = re.search(r"override `m_a=1500(\.0)?` is not used: the load is the recording's, m_a = ([\d.]+) kg; pass scenario_load=True", both)
    assert m_a and float(m_a.group(2)) == pytest.approx(c.params["load"]["added_mass_kg"], abs=0.05)
    assert c.params["load"]["added_mass_kg"] == pytest.approx(250, rel=0.02)
    assert c.params["exciter"]["freq_hz"] == pytest.approx(51, rel=1e-3)
    # With the scenario's load asked for, only the frequency is replaced, and warned of.
    with pytest.warns(UserWarning) as caught:
        c = compactor.compare(rec_path, layout, window=(5.0, 5.3), scenario=s, scenario_load=True)
    assert [str(w.message) for w in caught if "m_a" in str(w.message)] == []
    assert c.params["load"]["added_mass_kg"] == 1500
    # A key overridden twice is warned of once, by the override that took effect.
    with pytest.warns(UserWarning) as caught:
        compactor.compare(rec_path, layout, window=(5.0, 5.3), scenario=compactor.Scenario("frame1", {"m_a": 1500}).with_overrides({"m_a": 1600}))
    texts = [str(w.message) for w in caught]
    assert len(texts) == 1 and "`m_a=1600` is not used" in texts[0], texts
    # The same scenario without those overrides warns of nothing.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        compactor.compare(rec_path, layout, window=(5.0, 5.3), scenario=compactor.Scenario("frame1", {"k_e": 8.5e7}))
    with pytest.warns(UserWarning) as caught:
        compactor.fit(rec_path, layout, window=(5.0, 5.4), scenario=s, starts=1)
    texts = sorted(str(w.message) for w in caught)
    assert len(texts) == 2 and texts[0].startswith("fit: the scenario's override `f=35")
    assert texts[1].startswith("fit: the scenario's override `m_a=1500")
