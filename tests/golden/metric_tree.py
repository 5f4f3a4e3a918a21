"""Comparison of two metric trees (nested dicts and lists of numbers, flags and strings), as
the golden checks use it: numbers within a relative tolerance, everything else equal."""

from __future__ import annotations

import math

RTOL = 0.01
ATOL = 1e-6  # [m, N, rad, s]: for values whose golden figure is near zero


def mismatches(got: object, expected: object, path: str = "", rtol: float = RTOL) -> list[str]:
    """Where two metric trees differ: numbers beyond ±``rtol`` (or :data:`ATOL` near zero),
    anything else (flags, strings, ``None``, keys, lengths) unequal; one line each."""
    if isinstance(expected, dict) and isinstance(got, dict):
        if got.keys() != expected.keys():
            return [f"{path}: keys {sorted(got)} against {sorted(expected)}"]
        return [m for k in expected for m in mismatches(got[k], expected[k], f"{path}/{k}", rtol)]
    if isinstance(expected, list) and isinstance(got, list):
        if len(got) != len(expected):
            return [f"{path}: {len(got)} entries against {len(expected)}"]
        return [
            m
            for i, (g, e) in enumerate(zip(got, expected, strict=True))
            for m in mismatches(g, e, f"{path}/{i}", rtol)
        ]
    numbers = (int, float)
    if (
        isinstance(expected, numbers)
        and isinstance(got, numbers)
        and not isinstance(expected, bool)
        and not isinstance(got, bool)
    ):
        if math.isclose(got, expected, rel_tol=rtol, abs_tol=ATOL):
            return []
        return [f"{path}: {got!r} against {expected!r} (±{rtol:.0%})"]
    return [] if got == expected else [f"{path}: {got!r} against {expected!r}"]
