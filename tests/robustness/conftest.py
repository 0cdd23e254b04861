"""Fixtures of the robustness tests; puts this directory on sys.path for robust_strategies."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
