"""Puts this directory on sys.path for the shared helper control_reference."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
