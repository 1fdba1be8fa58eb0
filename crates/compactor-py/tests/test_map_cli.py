"""`compactor.map` gives the cells of the CLI's `compactor map`: every column of `map.csv`,
value for value (the CSV's floats are the shortest text that reads back to the same bits)."""

import csv
import json
import math

import pytest

import compactor
from conftest import run_cli

CASES = {
    # frequency x load: periodic loss of contact, double jump, a chaotic cell (55 Hz, 0 kg).
    "freq-load": (["--freq", "40,51,55", "--load", "0,350"],
                  dict(freq_hz=[40, 51, 55], m_a_kg=[0, 350])),
    # the load as a force and a soil-stiffness axis (the third axis, k_p and c_e following).
    "force-soil": (["--freq", "51", "--load-force", "3000,6000", "--soil-stiffness", "4e7,8e7"],
                   dict(freq_hz=51, hold_down_n=[3000, 6000], k_e_n_per_m=[4e7, 8e7])),
}


def read_map_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def same(text, value):
    """A `map.csv` field against the Python column's value."""
    if isinstance(value, str):
        return text == value
    if isinstance(value, float) and math.isnan(value):
        return text == ""
    return text != "" and float(text) == value


@pytest.mark.parametrize("case", sorted(CASES))
def test_map_equals_the_cli_map_csv(cli, tmp_path, case):
    args, kwargs = CASES[case]
    out = tmp_path / "map"
    run_cli(cli, "map", "--scenario", "frame1", *args, "--threads", "2", "--quiet", "--out", str(out))
    header, rows = read_map_csv(out / "map.csv")

    m = compactor.map("frame1", threads=1, **kwargs)
    columns = m["columns"]
    assert list(columns) == header
    assert len(rows) == len(columns["cell"]) == math.prod(m["shape"])
    for i, row in enumerate(rows):
        for name, text in zip(header, row):
            value = columns[name][i]
            value = value.item() if hasattr(value, "item") else value
            assert same(text, value), f"cell {i}, {name}: map.csv {text!r}, Python {value!r}"

    # map.json counts the modes at its top level; per sweep direction only with --sweep.
    doc = json.loads((out / "map.json").read_text())
    assert doc["counts"] == m["counts"]
    assert doc["counts_by_sweep"] is None
