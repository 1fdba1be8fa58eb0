"""Fixtures of the compactor package's tests: the repository and a synthetic recording.

The suite needs nothing but the package and the repository's files: the recording is made by
``compactor.synthesize_recording``, and the CLI's outputs it compares with are committed
golden files (tests/golden/). Where ``COMPACTOR_BIN`` names a ``compactor`` binary (as
``.ci/run`` sets it), tests/test_map_cli.py also checks that those files are still the CLI's.
"""

import pathlib

import pytest

import compactor

ROOT = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def root() -> pathlib.Path:
    """The workspace root (where tests/golden, scenarios/ and docs/ are)."""
    return ROOT


@pytest.fixture(scope="session")
def synthetic(tmp_path_factory):
    """A synthetic DAQ CSV recording with its layout: frame 1 at 51 Hz with 250 kg, 6 s,
    through the sensor model (noise, offsets, quantisation), as the README's worked example
    (`compactor synth --scenario frame1 --m-a 250 --seconds 6`)."""
    d = tmp_path_factory.mktemp("rec")
    rec, layout = compactor.synthesize_recording(
        d / "rec.csv", compactor.Scenario("frame1", {"m_a": 250}), seconds=6)
    assert rec.is_file() and layout.is_file()
    return rec, layout
