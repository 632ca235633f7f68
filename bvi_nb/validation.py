"""Shared input checks: clear ``ValueError`` messages that name the argument.

Every public function of :mod:`bvi_nb` that takes a physical quantity checks it with one of
these helpers before any heavy work, so a wrong input fails at once with a message of the
form ``"speed must be a real number in m/s, got True (bool)"``.

* :func:`real` -- a real scalar: rejects ``bool`` (``True`` is not a speed), strings,
  ``None``, complex numbers, arrays, NaN and infinities.
* :func:`positive`, :func:`non_negative` -- the same with a sign condition.
* :func:`count` -- an integer (``2.5`` is refused, ``3.0`` is accepted as 3, ``True`` is
  refused) not below a minimum.
* :func:`interval`, :func:`probability` -- a real number in a stated interval (a damping
  ratio in ``[0, 1)``, Poisson's ratio in ``(-1, 0.5)``, a probability in ``(0, 1)``).
* :func:`reals`, :func:`integers`, :func:`array` -- a sequence of numbers (of a given length)
  or a numeric array (of a given number of dimensions), never a string, ``None`` or a bool.
* :func:`function_values` -- call a user's function and check that it returns one finite
  number per input point.
* :func:`spd_matrix` -- a symmetric positive definite matrix of a given shape.
* :func:`one_of`, :func:`boolean`, :func:`seed`, :func:`file_path` -- a choice among names,
  ``True``/``False``, a random seed, a file name.
* :func:`bridge` -- a :class:`bvi_nb.bridges.Bridge` (a ``TypeError`` otherwise).
* :func:`instance` -- an instance of a given class (a ``TypeError`` otherwise).
* :func:`labels` -- a sequence of labels, never a bare string (one label per character).
* :func:`check_memory` -- refuse an allocation estimated to exceed the memory limit.

Every message names the argument, the value it got and what is allowed, e.g.
``"damping_ratios must be a sequence of 2 real numbers, got (0.02,) (tuple of 1)"``.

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
from collections.abc import Sequence

import numpy as np

__all__ = ["real", "positive", "non_negative", "count", "interval", "probability", "reals",
           "integers", "array", "function_values", "spd_matrix", "one_of", "boolean", "seed",
           "file_path", "bridge", "instance", "labels", "check_memory", "memory_limit",
           "format_bytes", "MEMORY_LIMIT_BYTES", "MEMORY_LIMIT_ENV", "BRIDGE_CLASS"]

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
    text = repr(value)
    if len(text) > 80:
        text = text[:60] + " ... " + text[-15:]
    kind = type(value).__name__
    if isinstance(value, np.ndarray):
        kind = f"array of shape {value.shape}"
    elif isinstance(value, list | tuple):
        kind = f"{kind} of {len(value)}"
    return f"{text} ({kind})"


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


def interval(name: str, value: object, low: float, high: float, *, unit: str = "",
             closed: tuple[bool, bool] = (True, True)) -> float:
    """``value`` as a finite ``float`` in the interval from ``low`` to ``high``.

    ``closed`` says whether each end belongs to it: ``(True, False)`` is ``[low, high)``.
    The message writes the interval as it is, e.g. ``"damping_ratio must lie in [0, 1),
    got 1.5"``.
    """
    out = real(name, value, unit)
    above = out >= low if closed[0] else out > low
    below = out <= high if closed[1] else out < high
    if not (above and below):
        text = f"{'[' if closed[0] else '('}{low:g}, {high:g}{']' if closed[1] else ')'}"
        raise ValueError(f"{name} must lie in {text}{_unit(unit)}, got {value!r}")
    return out


def probability(name: str, value: object) -> float:
    """``value`` as a ``float`` in the open interval ``(0, 1)``."""
    return interval(name, value, 0.0, 1.0, closed=(False, False))


def _numeric(name: str, value: object, what: str) -> np.ndarray:
    """``value`` as a float array; ``ValueError`` naming ``name`` if it holds anything but
    real numbers (strings, ``None``, bools, complex numbers, ragged nesting)."""
    if value is None or isinstance(value, str | bytes | bool | np.bool_ | dict | set):
        raise ValueError(f"{name} must be {what}, got {_describe(value)}")
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {what}, got {_describe(value)}") from None
    if raw.dtype.kind == "O":
        items = raw.ravel().tolist()
        if any(v is None or isinstance(v, bool | np.bool_) or not isinstance(v, numbers.Real)
               for v in items):
            raise ValueError(f"{name} must be {what}, got {_describe(value)}")
    elif raw.dtype.kind not in "iuf":
        raise ValueError(f"{name} must be {what}, got {_describe(value)}")
    return np.asarray(value, dtype=float)


def array(name: str, value: object, *, ndim: int | None = None, finite: bool = False,
          unit: str = "") -> np.ndarray:
    """``value`` as a float ``numpy`` array (``np.asarray(value, dtype=float)``).

    Refuses strings, ``None``, bools and non-numeric or ragged contents; with ``ndim`` the
    array must have that many dimensions, with ``finite`` no NaN or infinity.
    """
    dims = {0: "a real number", 1: "a 1-D array", 2: "a 2-D array"}.get(
        ndim, "an array" if ndim is None else f"a {ndim}-D array")
    what = dims + (" of real numbers" if ndim != 0 else "") + (f" in {unit}" if unit else "")
    out = _numeric(name, value, what)
    if ndim is not None and out.ndim != ndim:
        raise ValueError(f"{name} must be {what}, got shape {out.shape}")
    if finite and not np.all(np.isfinite(out)):
        bad = out[~np.isfinite(out)].ravel()
        raise ValueError(f"{name} must be finite, got {bad.size} NaN or infinite value(s) "
                         f"(first {bad[0]!r})")
    return out


def reals(name: str, value: object, *, length: int | None = None, min_length: int = 1,
          unit: str = "") -> np.ndarray:
    """``value`` as a 1-D float array of finite numbers: exactly ``length`` of them if given,
    otherwise at least ``min_length``."""
    size = f"{length}" if length is not None else f"at least {min_length}"
    what = f"a sequence of {size} real numbers" + (f" in {unit}" if unit else "")
    out = _numeric(name, value, what)
    if out.ndim != 1 or (length is not None and out.size != length) or out.size < min_length:
        raise ValueError(f"{name} must be {what}, got {_describe(value)}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name} must hold finite numbers, got {_describe(value)}")
    return out


def integers(name: str, value: object, *, length: int | None = None, minimum: int | None = None,
             maximum: int | None = None) -> tuple[int, ...]:
    """``value`` as a tuple of ``int`` (integral floats accepted, as by :func:`count`), of
    ``length`` items if given, each in ``[minimum, maximum]``."""
    size = "" if length is None else f"{length} "
    what = f"a sequence of {size}integers"
    if value is None or isinstance(value, str | bytes | dict | set) or not isinstance(
            value, Sequence | np.ndarray):
        raise ValueError(f"{name} must be {what}, got {_describe(value)}")
    items = list(np.asarray(value).ravel()) if isinstance(value, np.ndarray) else list(value)
    if length is not None and len(items) != length:
        raise ValueError(f"{name} must be {what}, got {_describe(value)}")
    low = -np.inf if minimum is None else minimum
    high = np.inf if maximum is None else maximum
    out = []
    for item in items:
        if isinstance(item, np.ndarray) and item.ndim == 0:
            item = item[()]
        ok = isinstance(item, numbers.Integral) or (
            isinstance(item, numbers.Real) and np.isfinite(float(item))
            and float(item).is_integer())
        if isinstance(item, bool | np.bool_) or not ok:
            raise ValueError(f"{name} must be {what}, got {_describe(value)} (item {item!r})")
        if not low <= int(item) <= high:
            bounds = (f">= {minimum}" if maximum is None else f"<= {maximum}" if minimum is None
                      else f"between {minimum} and {maximum}")
            raise ValueError(f"{name} must hold integers {bounds}, got {_describe(value)}")
        out.append(int(item))
    return tuple(out)


def function_values(name: str, function: object, argument: np.ndarray, *,
                    what: str = "input point", scalar: bool = False) -> np.ndarray:
    """Call ``function(argument)`` and return its values as a float array of the argument's
    shape: one finite number per ``what``.

    A function that is not callable, that returns something other than numbers, values of
    another shape (``scalar=True`` also lets a single number stand for all points) or NaN
    is refused with a ``ValueError`` naming ``name``.
    """
    if not callable(function):
        raise ValueError(f"{name} must be callable, got {_describe(function)}")
    argument = np.asarray(argument)
    result = function(argument)
    out = _numeric(f"{name}(...)", result, f"one real number per {what}")
    if not (out.shape == argument.shape or (scalar and out.ndim == 0)):
        also = " or a single number" if scalar else ""
        raise ValueError(
            f"{name} must return one value per {what}: an array of shape {argument.shape}"
            f"{also} for an argument of shape {argument.shape}, got shape {out.shape}")
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name} returned non-finite values (NaN or infinity): {out!r}")
    return out


def spd_matrix(name: str, value: object, shape: tuple[int, int], unit: str = "") -> np.ndarray:
    """``value`` as a float array of ``shape``, symmetric (to a relative ``1e-12``) and
    positive definite (its Cholesky factorisation exists)."""
    what = f"a symmetric positive definite {shape} matrix" + (f" [{unit}]" if unit else "")
    out = _numeric(name, value, what)
    if out.shape != shape or not np.all(np.isfinite(out)):
        raise ValueError(f"{name} must be {what}, got {_describe(value)}")
    if not np.allclose(out, out.T, rtol=1e-12, atol=0.0):
        raise ValueError(f"{name} must be {what}; it is not symmetric: {out.tolist()}")
    try:
        np.linalg.cholesky(out)
    except np.linalg.LinAlgError:
        eig = np.linalg.eigvalsh(0.5 * (out + out.T))
        raise ValueError(f"{name} must be {what}; its eigenvalues are "
                         f"{', '.join(f'{e:.4g}' for e in eig)}") from None
    return out


def one_of(name: str, value: object, choices: Sequence[object]) -> object:
    """``value`` if it is one of ``choices`` (compared with ``==``, same type family)."""
    for choice in choices:
        if type(value) is type(choice) and value == choice:
            return value
    raise ValueError(f"{name} must be one of {tuple(choices)!r}, got {_describe(value)}")


def boolean(name: str, value: object) -> bool:
    """``value`` as a ``bool``; only ``True`` and ``False`` (numpy's too) are accepted."""
    if not isinstance(value, bool | np.bool_):
        raise ValueError(f"{name} must be True or False, got {_describe(value)}")
    return bool(value)


def seed(name: str, value: object, *, sequence: bool = False) -> int | np.random.SeedSequence:
    """A random seed: a non-negative ``int`` (or, with ``sequence=True``, a
    ``numpy.random.SeedSequence``, returned as it is)."""
    if sequence and isinstance(value, np.random.SeedSequence):
        return value
    allowed = "a non-negative int" + (" or a SeedSequence" if sequence else "")
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral) or (
            int(value) < 0):
        raise ValueError(f"{name} must be {allowed}, got {_describe(value)}")
    return int(value)


def file_path(name: str, value: object) -> os.PathLike | str:
    """``value`` if it is a file name: a ``str`` or an ``os.PathLike``."""
    if not isinstance(value, str | os.PathLike) or (isinstance(value, str) and not value):
        raise ValueError(f"{name} must be a file name (str or os.PathLike), got "
                         f"{_describe(value)}")
    return value


#: Where :class:`bvi_nb.bridges.Bridge` is defined, for :func:`bridge`.
BRIDGE_CLASS = ("bvi_nb.bridges.model", "Bridge")


def bridge(name: str, value: object):
    """``value`` if it is a :class:`bvi_nb.bridges.Bridge` (or a subclass); a ``TypeError``
    naming ``name`` otherwise, e.g. ``"bridge must be a bvi_nb.bridges.Bridge, got None
    (NoneType)"``.

    Call it before any attribute of the bridge is read, so ``None``, a string or a number
    fails here rather than with an ``AttributeError`` deep inside. This module sits below
    :mod:`bvi_nb.bridges` (which imports it), so it cannot import the class; it looks for
    the class by its module and name (:data:`BRIDGE_CLASS`) in the value's method
    resolution order, which is the test ``isinstance`` makes.
    """
    module, cls = BRIDGE_CLASS
    if not any(c.__module__ == module and c.__qualname__ == cls for c in type(value).__mro__):
        raise TypeError(f"{name} must be a bvi_nb.bridges.Bridge, got {_describe(value)}")
    return value


def instance(name: str, value: object, kind: type | tuple[type, ...], what: str):
    """``value`` if it is an instance of ``kind``; a ``TypeError`` naming ``name`` otherwise,
    e.g. ``"spec must be a bvi_nb.driveby.Spectrum, got 'x' (str)"`` (``what`` is the
    class's name as a user writes it)."""
    if not isinstance(value, kind):
        raise TypeError(f"{name} must be a {what}, got {_describe(value)}")
    return value


def labels(name: str, value: object) -> tuple:
    """``value`` as a tuple of labels: a list, tuple or array of them. A ``str`` is refused
    (it would give one label per character), and so is a number or ``None``."""
    if isinstance(value, str | bytes) or not isinstance(value, Sequence | np.ndarray):
        raise ValueError(f"{name} must be a sequence of labels, got {_describe(value)}")
    return tuple(np.asarray(value).ravel().tolist()) if isinstance(value, np.ndarray) else (
        tuple(value))
