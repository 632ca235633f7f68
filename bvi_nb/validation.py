"""Shared input checks: clear ``ValueError`` messages that name the argument.

Every public function of :mod:`bvi_nb` that takes a physical quantity checks it with one of
these helpers before any heavy work, so a wrong input fails at once with a message of the
form ``"speed must be a real number in m/s, got True (bool)"``.

* :func:`real` -- a real scalar: rejects ``bool`` (``True`` is not a speed), strings,
  ``None``, complex numbers, arrays, NaN and infinities.
* :func:`positive`, :func:`non_negative` -- the same with a sign condition.
* :func:`count` -- an integer (``2.5`` is refused, ``3.0`` is accepted as 3, ``True`` is
  refused) not below a minimum.
* :func:`check_memory` -- refuse an allocation estimated to exceed the memory limit.

Memory limit
------------
Large requests (``n_samples=10**5`` profiles, a crawling ``speed``, a huge ``free_time``, a
huge mesh) are estimated before anything is allocated and refused with the estimate and the
limit, instead of ending in ``MemoryError`` or running for minutes. The limit is
:data:`MEMORY_LIMIT_BYTES` -- by default ``min(8 GiB, half the physical memory)`` -- or the
environment variable ``BVI_NB_MEMORY_LIMIT`` (bytes, or with a suffix ``KiB``, ``MiB``,
``GiB``, ``kB``, ``MB``, ``GB``), read at each check so it can be changed in a running
session; assigning ``bvi_nb.validation.MEMORY_LIMIT_BYTES`` works too. The estimates count
the arrays the code allocates, not Python's overhead, so they are lower bounds.
"""

from __future__ import annotations

import numbers
import os

import numpy as np

__all__ = ["real", "positive", "non_negative", "count", "check_memory", "memory_limit",
           "format_bytes", "MEMORY_LIMIT_BYTES", "MEMORY_LIMIT_ENV"]

GIB = 1024**3
#: Name of the environment variable overriding :data:`MEMORY_LIMIT_BYTES`.
MEMORY_LIMIT_ENV = "BVI_NB_MEMORY_LIMIT"


def _physical_memory() -> int | None:
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not POSIX
        return None


def _default_limit() -> int:
    physical = _physical_memory()
    return 8 * GIB if physical is None else int(min(8 * GIB, 0.5 * physical))


#: Default memory limit [bytes] for one request: ``min(8 GiB, 0.5 x physical memory)``.
MEMORY_LIMIT_BYTES: int = _default_limit()

_SUFFIXES = {"kib": 1024, "mib": 1024**2, "gib": GIB, "tib": 1024**4,
             "kb": 1e3, "mb": 1e6, "gb": 1e9, "tb": 1e12, "b": 1}


def _parse_bytes(text: str) -> int:
    s = text.strip().lower().replace(" ", "")
    scale = 1
    for suffix in sorted(_SUFFIXES, key=len, reverse=True):
        if s.endswith(suffix):
            s, scale = s[: -len(suffix)], _SUFFIXES[suffix]
            break
    try:
        value = float(s) * scale
    except ValueError:
        raise ValueError(f"{MEMORY_LIMIT_ENV}={text!r} is not a size in bytes "
                         "(e.g. 4000000000, 4GiB or 512MiB)") from None
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{MEMORY_LIMIT_ENV}={text!r} must be a positive size")
    return int(value)


def memory_limit(limit: float | None = None) -> int:
    """The memory limit [bytes]: ``limit`` if given, else ``$BVI_NB_MEMORY_LIMIT``, else
    :data:`MEMORY_LIMIT_BYTES`."""
    if limit is not None:
        return int(positive("memory limit", limit, "bytes"))
    env = os.environ.get(MEMORY_LIMIT_ENV)
    if env:
        return _parse_bytes(env)
    return int(MEMORY_LIMIT_BYTES)


def format_bytes(n: float) -> str:
    """``n`` bytes as a short human-readable string (binary units)."""
    for unit, size in (("TiB", 1024**4), ("GiB", GIB), ("MiB", 1024**2), ("KiB", 1024)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{int(n)} B"


def check_memory(what: str, n_bytes: float, *, limit: float | None = None,
                 hint: str = "") -> None:
    """Raise ``ValueError`` if ``n_bytes`` (an estimate for ``what``) exceeds the limit.

    Parameters
    ----------
    what : str
        What would be allocated, for the message.
    n_bytes : float
        Estimated size [bytes].
    limit : float, optional
        Limit [bytes]; default :func:`memory_limit`.
    hint : str
        Extra advice appended to the message (e.g. "use fewer samples per chunk").
    """
    cap = memory_limit(limit)
    if n_bytes > cap:
        raise ValueError(
            f"{what} would need about {format_bytes(n_bytes)}, more than the memory limit "
            f"{format_bytes(cap)} (set bvi_nb.validation.MEMORY_LIMIT_BYTES or the "
            f"environment variable {MEMORY_LIMIT_ENV} to change it)"
            + (f"; {hint}" if hint else ""))


def _describe(value: object) -> str:
    return f"{value!r} ({type(value).__name__})"


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def real(name: str, value: object, unit: str = "") -> float:
    """``value`` as a finite ``float``; ``ValueError`` naming ``name`` otherwise.

    Accepts Python and numpy integers and floats (and 0-d numeric arrays); refuses
    ``bool``, strings, ``None``, complex numbers, sequences, NaN and infinities.
    """
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value[()]
    if (isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real)):
        in_unit = f" in {unit}" if unit else ""
        raise ValueError(f"{name} must be a real number{in_unit}, got {_describe(value)}")
    out = float(value)
    if not np.isfinite(out):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return out


def positive(name: str, value: object, unit: str = "") -> float:
    """``value`` as a finite ``float > 0`` (see :func:`real`)."""
    out = real(name, value, unit)
    if out <= 0:
        raise ValueError(f"{name} must be > 0{_unit(unit)}, got {value!r}")
    return out


def non_negative(name: str, value: object, unit: str = "") -> float:
    """``value`` as a finite ``float >= 0`` (see :func:`real`)."""
    out = real(name, value, unit)
    if out < 0:
        raise ValueError(f"{name} must be >= 0{_unit(unit)}, got {value!r}")
    return out


def count(name: str, value: object, minimum: int = 1, maximum: int | None = None) -> int:
    """``value`` as an ``int`` in ``[minimum, maximum]``.

    Integral floats (``3.0``) are accepted; ``2.5``, ``True``, strings and ``None`` are not.
    """
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    ok = isinstance(value, numbers.Integral) or (
        isinstance(value, numbers.Real) and np.isfinite(float(value))
        and float(value).is_integer())
    if isinstance(value, bool | np.bool_) or not ok:
        raise ValueError(f"{name} must be an integer, got {_describe(value)}")
    out = int(value)
    if out < minimum or (maximum is not None and out > maximum):
        bounds = f">= {minimum}" if maximum is None else f"between {minimum} and {maximum}"
        raise ValueError(f"{name} must be an integer {bounds}, got {value!r}")
    return out
