"""Shared test setup. LCM never leaves this process in tests (docs/hardware.md)."""

import os

import pytest
from hypothesis import settings

os.environ["LCM_DEFAULT_URL"] = "memq://"


@pytest.fixture(autouse=True)
def _lcm_in_memory(monkeypatch):
    monkeypatch.setenv("LCM_DEFAULT_URL", "memq://")


# Property tests (hypothesis): random on a developer's machine, so that new
# counterexamples keep being found (and replayed from .hypothesis/); fixed examples
# under CI, so that a submission's result does not depend on the draw.
settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
settings.register_profile("dev", print_blob=True)
settings.load_profile("ci" if os.environ.get("CI") else "dev")
