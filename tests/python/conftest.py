"""Shared fixtures: paths to the source tree and the flapfsi command."""
import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("FLAPFSI_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
MAIN_CASE = SOURCE_DIR / "examples" / "cases" / "hawkmoth_forward.toml"


@pytest.fixture
def main_case():
    return MAIN_CASE


@pytest.fixture
def cli():
    path = os.environ.get("FLAPFSI_CLI")
    if not path:
        pytest.skip("FLAPFSI_CLI not set (run through ctest)")
    return path
