"""Fixtures of the kinematics tests; puts this directory on sys.path for kin_reference."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from aeroqp import models  # noqa: E402


@pytest.fixture(params=sorted(models.available()))
def model_name(request) -> str:
    """Every registered model."""
    return request.param
