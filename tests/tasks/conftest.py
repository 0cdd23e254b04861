"""Fixtures of the task tests; puts this directory on sys.path for fd_checker."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from aeroqp import models  # noqa: E402


@pytest.fixture(params=sorted(models.available()))
def robot(request):
    """Every registered model."""
    return models.load(request.param)
