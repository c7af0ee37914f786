"""Exceptions and warnings of railstab.

The command line turns an :class:`InputError` (and only that family) into exit
status 2 with one line: it is the caller's input that is wrong, and the message
names the input, its value and what is allowed.  Any other exception is a bug
of railstab and is shown as one.

Library code that checks its arguments raises :class:`InputError` (or a
subclass), which is a :class:`ValueError`, so code that catches ``ValueError``
keeps working.
"""

from __future__ import annotations

__all__ = ["InputError", "ParameterError", "LimitError", "RailstabWarning", "ParameterWarning"]


class InputError(ValueError):
    """An argument or input value is not allowed (the message says which and why)."""


class ParameterError(InputError):
    """A physical parameter has a value that makes the model meaningless
    (not a number, not finite, a negative mass, ...), or an unknown name."""


class LimitError(InputError):
    """A request exceeds a documented limit of work or memory (number of cars,
    grid points, file size, worker processes, ...); the message names the limit."""


class RailstabWarning(UserWarning):
    """Base class of railstab's warnings: the result is computed, but read it with care."""


class ParameterWarning(RailstabWarning):
    """A parameter lies outside its documented plausible range (the message
    names the parameter, its value and the range); the value is used as given."""
