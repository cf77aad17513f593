"""Shared test setup. LCM never leaves this process in tests (SPEC §8)."""

import os

import pytest

os.environ["LCM_DEFAULT_URL"] = "memq://"


@pytest.fixture(autouse=True)
def _lcm_in_memory(monkeypatch):
    monkeypatch.setenv("LCM_DEFAULT_URL", "memq://")
