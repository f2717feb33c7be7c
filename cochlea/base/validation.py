"""Validation at the package's boundary: each check names the argument, its value and what
is allowed, and raises ``TypeError`` (wrong kind) or ``ValueError`` (wrong value); read-only
arrays for frozen results.

These are the package's own helpers, not part of its public API.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


def _is_real(value) -> bool:
    """A real scalar (Python or numpy), not a bool: ``isinstance(True, int)`` is True."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool | np.bool_)


def check_real(name: str, value, low: float | None = None, high: float | None = None, *,
               open_low: bool = False, open_high: bool = False) -> float:
    """Validate a finite real number within ``[low, high]``; returns it as a float.

    ``open_low`` / ``open_high`` exclude the bound itself (``low < value``). Strings, bools,
    complex numbers, ``None`` and arrays raise ``TypeError``; NaN, infinities and values out
    of range raise ``ValueError``; both messages name ``name`` and the value.

    Examples
    --------
    >>> check_real("tol", 1e-6, 0.0, open_low=True)
    1e-06
    >>> check_real("tol", 0.0, 0.0, open_low=True)
    Traceback (most recent call last):
    ...
    ValueError: tol must be > 0.0, got 0.0
    """
    if not _is_real(value):
        raise TypeError(f"{name} must be a finite real number, got {type(value).__name__} "
                        f"{value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be a finite real number, got {value!r}")
    if low is not None and (v < low or (open_low and v == low)):
        raise ValueError(f"{name} must be {'>' if open_low else '>='} {low}, got {value!r}")
    if high is not None and (v > high or (open_high and v == high)):
        raise ValueError(f"{name} must be {'<' if open_high else '<='} {high}, got {value!r}")
    return v


def check_integer(name: str, value, low: int | None = None, high: int | None = None) -> int:
    """Validate an integer (Python or numpy, not a bool) within ``[low, high]``; returns it.

    Examples
    --------
    >>> check_integer("n_track", 401, 2)
    401
    >>> check_integer("n_track", 2.5, 2)
    Traceback (most recent call last):
    ...
    TypeError: n_track must be an integer, got float 2.5
    """
    if not isinstance(value, numbers.Integral) or isinstance(value, bool | np.bool_):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    n = int(value)
    if (low is not None and n < low) or (high is not None and n > high):
        allowed = (f"in [{low}, {high}]" if low is not None and high is not None
                   else f">= {low}" if low is not None else f"<= {high}")
        raise ValueError(f"{name} must be an integer {allowed}, got {value!r}")
    return n


def check_index(name: str, value, size: int) -> int:
    """Validate an index ``0 <= value < size`` (no negative indices: they wrap silently).

    Examples
    --------
    >>> check_index("n", 3, 16)
    3
    >>> check_index("n", -1, 16)
    Traceback (most recent call last):
    ...
    ValueError: n must be an integer in [0, 15], got -1
    """
    return check_integer(name, value, 0, size - 1)


def check_instance(name: str, value, cls, what: str | None = None):
    """Raise ``TypeError`` unless ``value`` is a ``cls``; returns ``value``.

    Examples
    --------
    >>> from cochlea import BoxModel
    >>> check_instance("model", BoxModel(), BoxModel).bm_mass
    0.03
    >>> check_instance("model", None, BoxModel)
    Traceback (most recent call last):
    ...
    TypeError: model must be a BoxModel, got NoneType None
    """
    if not isinstance(value, cls):
        names = " or ".join(c.__name__ for c in (cls if isinstance(cls, tuple) else (cls,)))
        raise TypeError(f"{name} must be {what or 'a ' + names}, got "
                        f"{type(value).__name__} {value!r}"[:300])
    return value


def check_array(name: str, value, shape: tuple | None = None, *, ndim: int | None = None,
                dtype=float, finite: bool = True) -> np.ndarray:
    """Validate an array argument: numeric, of ``shape`` (``None`` entries: any length).

    ``dtype`` is ``float`` or ``complex``; a complex array where a real one is meant, bools,
    strings and objects raise ``TypeError``; a wrong shape, or (with ``finite``) NaN or inf,
    ``ValueError``. Returns ``numpy.asarray(value, dtype)`` (no copy if it already is one).
    Checks the whole array once: for arguments, not inner loops.

    Examples
    --------
    >>> check_array("v", [1.0, 2.0], (2,))
    array([1., 2.])
    >>> check_array("v", [1.0, 2.0], (3,))
    Traceback (most recent call last):
    ...
    ValueError: v must have shape (3,), got shape (2,)
    """
    arr = None
    if value is not None and not isinstance(value, str | bytes):
        try:
            arr = np.asarray(value)
        except (TypeError, ValueError):   # ragged nested sequences
            arr = None
    kinds = "iuf" if dtype is float else "iufc"
    if arr is None or arr.dtype.kind not in kinds:
        want = "real" if dtype is float else "numeric"
        got = (f"an array of {arr.dtype}" if arr is not None
               else f"{type(value).__name__} {value!r}"[:200])
        raise TypeError(f"{name} must be a {want} array, got {got}")
    arr = arr.astype(dtype, copy=False)
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must be a {ndim}D array, got shape {arr.shape}")
    if shape is not None and (arr.ndim != len(shape) or any(
            s is not None and s != a for s, a in zip(shape, arr.shape, strict=True))):
        want = "(" + ", ".join("any" if s is None else str(s) for s in shape) + \
            ("," if len(shape) == 1 else "") + ")"
        raise ValueError(f"{name} must have shape {want}, got shape {arr.shape}")
    if finite and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite; it contains NaN or inf")
    return arr


def _unwritable(a: np.ndarray) -> bool:
    """True if neither ``a`` nor any array it is a view of can be written through numpy."""
    while isinstance(a, np.ndarray):
        if a.flags.writeable:
            return False
        a = a.base
    return True


def _seal(a: np.ndarray) -> np.ndarray:
    """Make a freshly computed array (and the arrays it views) read-only, in place.

    For the package's own results, before they go into a frozen result class: no copy.
    """
    b = a
    while isinstance(b, np.ndarray):
        b.setflags(write=False)
        b = b.base
    return a


def _freeze(obj, names) -> None:
    """In a frozen dataclass's ``__post_init__``: make the array fields ``names`` read-only.

    An array that is already read-only all the way down (a sealed result) is kept as it is;
    any other (the caller's, still writable) is copied first, so that freezing the result
    neither changes the caller's array nor lets the caller change the result.
    """
    for name in names:
        a = getattr(obj, name)
        if not isinstance(a, np.ndarray):
            raise TypeError(f"{name} must be a numpy array, got {type(a).__name__}")
        if not _unwritable(a):
            a = a.copy()
            a.setflags(write=False)
            object.__setattr__(obj, name, a)


def _check_shapes(obj, shapes, where: str = "") -> None:
    """In a result class's ``__post_init__``: each field ``name`` of ``shapes`` (pairs
    ``(name, shape)``) has that shape, else ``ValueError`` (``where`` ends its first part)."""
    for name, shape in shapes:
        got = getattr(obj, name).shape
        if got != shape:
            raise ValueError(f"{name} must have shape {shape}{where}, got {got}")


def _check_real(name: str, value, strict: bool = True) -> None:
    """``value`` must be a finite real number, > 0 (``strict``) or >= 0."""
    check_real(name, value, 0.0, open_low=strict)


def check_frequency(frequency, name: str = "frequency") -> float:
    """Validate a driving frequency (Hz): a finite real number > 0; returns it as a float.

    Examples
    --------
    >>> check_frequency(1000)
    1000.0
    >>> check_frequency(-1.0)
    Traceback (most recent call last):
    ...
    ValueError: frequency must be finite and > 0 Hz, got -1.0
    """
    if not _is_real(frequency):
        raise TypeError(f"{name} must be a real number in Hz, got "
                        f"{type(frequency).__name__} {frequency!r}")
    f = float(frequency)
    if not math.isfinite(f) or f <= 0:
        raise ValueError(f"{name} must be finite and > 0 Hz, got {frequency!r}")
    return f


def check_positions(x, length: float | None = None, name: str = "x") -> np.ndarray:
    """Validate positions along the cochlea (m): a finite 1D array, within ``[0, length]``.

    A scalar becomes a 1-element array. Returns a float array.

    Examples
    --------
    >>> check_positions(0.01, 35e-3)
    array([0.01])
    >>> check_positions([0.0, 0.04], 35e-3)
    Traceback (most recent call last):
    ...
    ValueError: x must lie in [0, 0.035] m (the cochlea's length); got values in [0.0, 0.04] m
    """
    arr = np.atleast_1d(check_array(name, x, finite=False))
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a scalar or a 1D array of positions in m, "
                         f"got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(f"{name} must hold at least one position, got an empty array")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (positions in m); it contains NaN or inf")
    if length is not None and (arr.min() < 0 or arr.max() > length * (1 + 1e-12)):
        raise ValueError(
            f"{name} must lie in [0, {length}] m (the cochlea's length); "
            f"got values in [{arr.min()}, {arr.max()}] m"
        )
    return arr
