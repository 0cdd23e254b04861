"""Typed exceptions raised by aeroqp. Each subclasses the matching builtin so ``except ValueError`` works."""


class AeroqpError(Exception):
    """Base class of every aeroqp exception."""


class ShapeError(AeroqpError, ValueError):
    """An array argument has the wrong shape; the message names the argument and the expected shape."""


class NonFiniteError(AeroqpError, ValueError):
    """An array argument holds NaN or Inf where finite values are required."""


class BoundsError(AeroqpError, ValueError):
    """Inconsistent limits: lower > upper, or a limit that cannot be used."""


class EmptyLevelError(AeroqpError, ValueError):
    """A hierarchy level with no task, or a task with no row where rows are required."""


class UnknownNameError(AeroqpError, KeyError):
    """An unknown frame, joint, model or scenario name; the message lists the known names."""

    def __str__(self) -> str:  # KeyError quotes its argument; keep the message readable
        return str(self.args[0]) if self.args else ""


class ModelError(AeroqpError, ValueError):
    """A malformed robot model: broken URDF, inconsistent DH table, bad chain."""
