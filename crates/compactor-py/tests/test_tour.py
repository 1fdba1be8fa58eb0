"""docs/python-tour.py, the notebook-style tour of docs/python.md, runs top to bottom; with
matplotlib installed it draws its three pictures."""

import os
import runpy

import pytest


def test_the_tour_runs_top_to_bottom(root, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    ns = runpy.run_path(str(root / "docs" / "python-tour.py"), run_name="__main__")
    out = tmp_path / "compactor-tour"
    assert (out / "rec.csv").is_file() and (out / "rec.toml").is_file()
    m = ns["m"]
    assert ns["df"].shape[0] == m.shape[0] * m.shape[1]
    assert ns["cell"].mode == ns["df"].loc[(250.0, 50.0), "mode"]
    assert ns["comparison"].modes_equal
    pictures = sorted(p.name for p in out.glob("*.png"))
    if ns["plt"] is None:
        pytest.skip("matplotlib is not installed: the tour ran without its pictures")
    assert pictures == ["cell-forces.png", "modes.png", "recording-forces.png"]
    assert all(os.path.getsize(out / p) > 10_000 for p in pictures)


def test_the_reference_examples_run(root, monkeypatch):
    """docs/python.md's code blocks, in order, from the repository's root (its paths are)."""
    import re

    text = (root / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 3
    sample = root.parent / "shared" / "field-samples" / "lane2_pass1.csv"
    monkeypatch.chdir(root)
    ns = {}
    for block in blocks:
        if "field-samples" in block and not sample.is_file():
            pytest.skip(f"needs the field sample {sample} (shared/ beside the repository)")
        exec(compile(block, "docs/python.md", "exec"), ns)
    assert ns["r"].reproduced and ns["c"].modes_equal
    assert ns["state"].mode == "double_jump" and ns["m"].shape == (9, 31)
