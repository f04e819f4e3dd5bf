"""The package's one exception type for refused input."""

from __future__ import annotations

from ._quadplan import InvalidInput


def invalid(field: str, reason: str) -> InvalidInput:
    """An ``InvalidInput`` naming ``field``, as the native code raises it."""
    err = InvalidInput(f"invalid {field}: {reason}")
    err.field = field
    return err


#: The largest seed and count the native code takes (an unsigned 64-bit int).
U64_MAX = 2**64 - 1


def integer(field: str, value: object, lo: int = 0, hi: int = U64_MAX) -> int:
    """``value`` as an int in ``lo..=hi``: a ``TypeError`` naming ``field``
    for anything but an int (``bool`` included), an ``InvalidInput`` for one
    out of range (never the bindings' ``OverflowError``)."""
    import numbers

    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{field} must be an int, got {type(value).__name__} {value!r}")
    v = int(value)
    if not lo <= v <= hi:
        raise invalid(field, f"must be {lo}..={hi}, got {v}")
    return v
