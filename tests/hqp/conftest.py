"""Puts this directory on sys.path for the shared helpers hqp_reference and hqp_problems."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
