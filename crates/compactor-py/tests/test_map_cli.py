"""`compactor.classify_map` gives the cells of the CLI's `compactor map`: every column of
`map.csv`, value for value (the CSV's floats are the shortest text that reads back to the same
bits), against `map.csv` files the CLI wrote, committed in tests/golden/ (how each was made is
in CASES). With `COMPACTOR_BIN` set, the CLI is run again and its `map.csv` must still be the
committed one, so a change of the CLI's cells cannot leave a stale golden file."""

import csv
import json
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import compactor

GOLDEN = pathlib.Path(__file__).resolve().parent / "golden"

CASES = {
    # frequency x load: periodic loss of contact, double jump, a chaotic cell (55 Hz, 0 kg).
    # The CLI's first axis varies fastest, C order's last: the axes are given reversed.
    "freq-load": (["--freq", "40,51,55", "--load", "0,350"],
                  {"m_a_kg": [0, 350], "freq_hz": [40, 51, 55]}),
    # the load as a force and a soil-stiffness axis (the third axis, k_p and c_e following).
    "force-soil": (["--freq", "51", "--load-force", "3000,6000", "--soil-stiffness", "4e7,8e7"],
                   {"k_e_n_per_m": [4e7, 8e7], "hold_down_n": [3000, 6000], "freq_hz": 51}),
    # the rocking model (its per-edge columns after the compaction values): periodic loss of
    # contact, period 2, chaos and a torus.
    "rocking": (["--model", "rocking", "--freq", "40,51,55", "--load", "0,350"],
                {"m_a_kg": [0, 350], "freq_hz": [40, 51, 55]}),
}


def scenario(case):
    """The case's scenario for Python: frame 1, on the rocking model where the CLI's is."""
    if "--model" in CASES[case][0]:
        return compactor.Scenario("frame1", {"model": "rocking"})
    return "frame1"


def cli_args(case, out):
    return ["map", "--scenario", "frame1", *CASES[case][0], "--threads", "2", "--quiet",
            "--out", str(out)]


def read_map_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def same(text, value):
    """A `map.csv` field against the Python column's value (`None`, masked: an empty field)."""
    if value is None or value is np.ma.masked:
        return text == ""
    if isinstance(value, bool):
        return text == ("true" if value else "false")
    if isinstance(value, str):
        return text == value
    if isinstance(value, float) and math.isnan(value):
        return text == ""
    return text != "" and float(text) == value


@pytest.mark.parametrize("case", sorted(CASES))
def test_classify_map_equals_the_cli_map_csv(case):
    header, rows = read_map_csv(GOLDEN / f"map_{case}.csv")
    m = compactor.classify_map(scenario(case), CASES[case][1], threads=1)
    columns = m.columns
    assert sorted(columns) == sorted(header)
    # The figures in the CLI's order; the axes (first) in the order given.
    assert [c for c in columns if c not in m.axes] == [c for c in header if c not in m.axes]
    assert len(rows) == len(columns["cell"]) == math.prod(m.shape)
    for i, row in enumerate(rows):
        for name, text in zip(header, row):
            value = columns[name][i]
            if value is not np.ma.masked and hasattr(value, "item"):
                value = value.item()
            assert same(text, value), f"cell {i}, {name}: map.csv {text!r}, Python {value!r}"
    counted = {mode: sum(1 for r in rows if r[header.index("mode")] == mode)
               for mode in compactor.MODES}
    assert m.counts == counted


@pytest.mark.skipif(not os.environ.get("COMPACTOR_BIN"),
                    reason="needs COMPACTOR_BIN, a compactor binary (.ci/run sets it), to "
                           "check that tests/golden/map_*.csv are still the CLI's")
@pytest.mark.parametrize("case", sorted(CASES))
def test_the_golden_map_csv_is_still_the_clis(case, tmp_path):
    out = tmp_path / "map"
    r = subprocess.run([os.environ["COMPACTOR_BIN"], *cli_args(case, out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (out / "map.csv").read_text() == (GOLDEN / f"map_{case}.csv").read_text(), (
        f"the CLI's map.csv differs from tests/golden/map_{case}.csv: if the change is meant, "
        f"write it anew with `compactor {' '.join(cli_args(case, 'DIR'))}`")
    # map.json counts every mode of the model at its top level (the vertical model's: all but
    # rocking); per sweep direction only with --sweep.
    doc = json.loads((out / "map.json").read_text())
    with open(out / "map.csv", newline="") as f:
        modes = [row["mode"] for row in csv.DictReader(f)]
    of_model = [mode for mode in compactor.MODES if mode != "rocking" or case == "rocking"]
    assert doc["counts"] == {mode: modes.count(mode) for mode in of_model}
    assert doc["counts_by_sweep"] is None


def test_a_maps_cells_carry_their_compaction_values():
    """Frame 1 at 46 Hz is periodic loss of contact, at 51 Hz double jump (docs/ccc.md, "On a
    map"): CMV is meaningful in the first (flag ``None``) and flagged ``mode`` in the second,
    where RMV, the f/2 share, is large; k_B in N/m and Omega in J per period, as the names say."""
    m = compactor.classify_map("frame1", {"freq_hz": [46, 51]}, threads=1)
    c = m.columns
    assert list(c["mode"]) == ["periodic_loss_of_contact", "double_jump"]
    assert c["cmv_flag"][0] is None and c["cmv_flag"][1] == "mode"
    assert c["rmv_flag"][1] is None and c["rmv"][1] > 90 and c["rmv"][0] < 1
    assert c["k_b_flag"][0] is None and 1e6 < c["k_b_n_per_m"][0] < 1e8
    assert c["omega_flag"][1] is None and 10 < c["omega_j"][1] < 1000
