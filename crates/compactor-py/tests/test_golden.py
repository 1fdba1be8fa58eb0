"""The golden runs and the golden map of the Rust tests, through the Python module.

`tests/golden/*.golden` (tests/suite/golden.rs): the events and per-period figures of the last 4
periods of a bundled scenario at one load, compared with the Rust test's tolerances.
`tests/golden/map_frame1_small.csv` (crates/compactor-core/tests/golden_map.rs): a 5 x 4 map
of frame 1, and one of its cells through `classify`.
"""

import csv
import math
import pathlib
import re

import pytest

import compactor

HEADER = re.compile(
    r"scenario (\w+), m_a = ([0-9.]+) kg \(load mode (\w+)\), (\d+) periods of ([0-9.]+) Hz"
)


def golden_files(root):
    return sorted((root / "tests" / "golden").glob("*.golden"))


def section(text, name):
    rows, inside = [], False
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("["):
            inside = line == name
        elif inside and line and not line.startswith("#"):
            rows.append(line.split())
    return rows


def close(a, b, rel, floor):
    return abs(a - b) <= rel * abs(a) + floor


def pytest_generate_tests(metafunc):
    if "golden" in metafunc.fixturenames:
        root = pathlib.Path(__file__).resolve().parents[3]
        files = golden_files(root)
        assert files, "no tests/golden/*.golden"
        metafunc.parametrize("golden", files, ids=[f.stem for f in files])


def test_simulate_reproduces_the_golden_run(golden):
    text = golden.read_text()
    m = HEADER.search(text)
    assert m, f"{golden.name}: no header"
    name, m_a, mode, periods = m.group(1), float(m.group(2)), m.group(3), int(m.group(4))
    s = compactor.Scenario(name, {"m_a": m_a})
    assert s.params["load"]["mode"] == mode
    # 64 interior points per step for the amplitudes, as tests/suite/golden.rs.
    r = compactor.simulate(s, periods=periods, record_last=4, samples_per_step=64)
    T = r.period_s
    k0 = periods - 4

    ev = r.events
    got = [
        (int(math.floor(t / T)), kind, t - math.floor(t / T) * T, f)
        for t, kind, f in zip(ev["t_s"], ev["kind"], ev["force_after_n"])
        if math.floor(t / T) >= k0
    ]
    want = section(text, "[events]")
    assert len(got) == len(want), f"{golden.name}: {len(want)} events stored, {len(got)} now"
    for (k, kind, t_in, f), w in zip(got, want):
        assert (k, kind) == (int(w[0]), w[1])
        assert abs(t_in - float(w[2])) <= 1e-9, (k, kind, t_in, w[2])
        assert close(float(w[3]), f, 1e-6, 1e-3), (k, kind, f, w[3])

    p = r.periods
    want = section(text, "[periods]")
    assert list(p["index"]) == [int(w[0]) for w in want]
    # Columns as in the golden file, compared as tests/suite/golden.rs compares them.
    cols = [
        ("peak_force_n", "force"), ("min_force_n", "force"), ("contact_time_s", "time"),
        ("flight_time_s", "time"), ("touchdowns", "exact"), ("plastic_settlement_m", "figure"),
        ("soil_energy_j", "figure"), ("plate_p2p_m", "figure"), ("frame_p2p_m", "figure"),
    ]
    for j, (key, how) in enumerate(cols, start=1):
        stored = [float(w[j]) for w in want]
        scale = max(abs(x) for x in stored)
        for x, y in zip(stored, p[key]):
            ok = {
                "force": close(x, y, 1e-6, 1e-3),
                "time": abs(x - y) <= 1e-9,
                "exact": x == y,
                "figure": close(x, y, 1e-6, 1e-6 * scale),
            }[how]
            assert ok, f"{golden.name}: {key}: stored {x}, now {y}"


def golden_map(root):
    with open(root / "tests" / "golden" / "map_frame1_small.csv", newline="") as f:
        return list(csv.DictReader(f))


def check_cell(want, got):
    """The Rust test's rule: mode, period and touchdowns exactly, forces and rates to 1e-4
    relative; a chaotic or unresolved cell only by its label."""
    assert got["mode"] == want["mode"], (want, got)
    if want["mode"] in ("chaotic", "unresolved"):
        return
    for key in ("period", "touchdowns"):
        assert (str(got[key]) if got[key] is not None else "") == want[key], key
    for key in ("peak_force_n", "mean_peak_force_n", "contact_fraction", "settlement_rate_m_s"):
        a = float(want[key])
        assert abs(a - got[key]) <= 1e-4 * max(abs(a), 1e-12), (key, a, got[key])


def test_map_reproduces_the_golden_map(root):
    rows = golden_map(root)
    freqs = sorted({float(r["freq_hz"]) for r in rows})
    loads = sorted({float(r["m_a_kg"]) for r in rows})
    # The file's rows run frequency fastest: C order over (load, frequency).
    m = compactor.classify_map("frame1", {"m_a_kg": loads, "freq_hz": freqs})
    c = m.columns
    assert m.shape == (len(loads), len(freqs))
    assert len(c["cell"]) == len(rows)
    for i, want in enumerate(rows):
        assert (c["freq_hz"][i], c["m_a_kg"][i]) == (float(want["freq_hz"]), float(want["m_a_kg"]))
        check_cell(want, m.cell(i).to_dict())
    counted = {mode: sum(1 for r in rows if r["mode"] == mode) for mode in compactor.MODES}
    assert m.counts == counted


@pytest.mark.parametrize("freq, load", [(50.0, 500.0), (45.0, 0.0)])
def test_classify_reproduces_a_golden_cell(root, freq, load):
    want = next(
        r for r in golden_map(root) if float(r["freq_hz"]) == freq and float(r["m_a_kg"]) == load
    )
    got = compactor.classify(compactor.Scenario("frame1", {"f": freq, "m_a": load})).to_dict()
    assert list(got) == compactor.FIGURES
    check_cell(want, got)
    assert got["stop"] == "orbit_converged" and got["error"] is None
