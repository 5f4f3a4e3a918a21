"""Input checks shared by the math modules.

Every public function validates what it is given and raises a :class:`ValueError`
subclass whose message says what was wrong and what would be right. The helpers here
keep those messages uniform across modules. The per-period paths of the controllers build
their own value objects with :func:`unchecked` instead: what they pass was computed by the
controller itself, and validation belongs at the public boundary (docs/design.md, "Speed").
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

__all__ = ["ShapeError", "as_array", "as_finite_array", "check_finite", "unchecked"]

_DEFAULTS: dict[type, tuple[dict, frozenset]] = {}


class ShapeError(ValueError):
    """An array argument has the wrong shape."""


def as_array(value, shape: Sequence[int | None], name: str) -> np.ndarray:
    """Return ``value`` as a float64 array of ``shape``; ``None`` in ``shape`` matches any size.

    Raises:
        ShapeError: ``"{name} must have shape (3, 3), got (3,)"``.
    """
    array = np.asarray(value, dtype=float)
    expected = tuple(shape)
    if array.shape == expected:  # the common case, checked first: it runs every control period
        return array
    if array.ndim != len(expected) or any(
        want is not None and got != want for got, want in zip(array.shape, expected, strict=True)
    ):
        shown = "(" + ", ".join("n" if s is None else str(s) for s in expected) + ")"
        if len(expected) == 1:
            shown = shown[:-1] + ",)"
        raise ShapeError(f"{name} must have shape {shown}, got {array.shape}")
    return array


def check_finite(array: np.ndarray, name: str) -> np.ndarray:
    """Raise ``ValueError`` when ``array`` holds NaN or inf; return it unchanged otherwise."""
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite, got NaN or inf")
    return array


def as_finite_array(value, shape: Sequence[int | None], name: str) -> np.ndarray:
    """:func:`as_array` followed by :func:`check_finite`."""
    return check_finite(as_array(value, shape, name), name)


def unchecked(cls, **values):
    """An instance of the frozen dataclass ``cls`` with ``values`` taken as they are: no
    ``__post_init__`` checks, no copies. Fields not given take their defaults.

    For the control loop's own arrays, every period; the caller must not modify them while the
    instance is in use.
    """
    known = _DEFAULTS.get(cls)
    if known is None:
        fields = dataclasses.fields(cls)
        if hasattr(cls, "__slots__"):
            raise TypeError(f"unchecked needs a dataclass with an instance __dict__, not {cls}")
        known = _DEFAULTS[cls] = (
            {f.name: f.default for f in fields if f.default is not dataclasses.MISSING},
            frozenset(f.name for f in fields),
        )
    defaults, names = known
    if not names.issuperset(values):
        raise TypeError(f"{cls.__name__} has no field {sorted(set(values) - names)}")
    instance = object.__new__(cls)
    # a frozen dataclass only blocks __setattr__: its fields live in the instance __dict__
    fields = instance.__dict__
    fields.update(defaults)
    fields.update(values)
    return instance
