"""aeroqp: whole-body strict hierarchical QP control for floating-base manipulators.

The C++ kernel lives in :mod:`aeroqp._core`; this package orchestrates it.
"""

from aeroqp._core import __version__

__all__ = ["__version__"]
