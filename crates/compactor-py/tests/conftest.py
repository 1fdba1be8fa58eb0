"""Fixtures of the compactor package's tests: the repository and the `compactor` binary.

The binary is what the CLI comparison and the synthetic recordings need: ``COMPACTOR_BIN``
when set (``.ci/run`` sets it to the one ``cargo test --workspace`` built), else it is built
here with ``cargo build --profile test -p compactor-cli`` (the same artifacts as ``cargo
test``'s, so after ``cargo test`` nothing is rebuilt).
"""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    """The workspace root (where tests/golden and layouts/ are)."""
    return ROOT


@pytest.fixture(scope="session")
def cli() -> pathlib.Path:
    """The path of the `compactor` binary."""
    given = os.environ.get("COMPACTOR_BIN")
    if given:
        path = pathlib.Path(given)
        assert path.is_file(), f"COMPACTOR_BIN={given}: no such file"
        return path
    env = {k: v for k, v in os.environ.items() if k != "CARGO_TARGET_DIR"}
    subprocess.run(
        ["cargo", "build", "--quiet", "--profile", "test", "-p", "compactor-cli"],
        cwd=ROOT,
        env=env,
        check=True,
    )
    meta = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps"],
        cwd=ROOT,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    return pathlib.Path(json.loads(meta.stdout)["target_directory"]) / "debug" / "compactor"


def run_cli(cli: pathlib.Path, *args: str) -> subprocess.CompletedProcess:
    """Runs `compactor ARGS...`, failing the test with its stderr when it fails."""
    r = subprocess.run([str(cli), *args], capture_output=True, text=True)
    assert r.returncode == 0, f"compactor {' '.join(args)}: exit {r.returncode}\n{r.stderr}"
    return r


@pytest.fixture(scope="session")
def synthetic(cli, tmp_path_factory):
    """A synthetic DAQ CSV recording with its layout: frame 1 at 51 Hz with 250 kg, 6 s, made by
    `compactor synth` through the sensor model (noise, offsets, quantisation), as the README's
    worked example."""
    d = tmp_path_factory.mktemp("rec")
    rec = d / "rec.csv"
    run_cli(cli, "synth", "--scenario", "frame1", "--m-a", "250", "--seconds", "6",
            "--format", "csv", "--out", str(rec), "--quiet")
    layout = d / "rec.toml"
    assert rec.is_file() and layout.is_file()
    return rec, layout
