"""Validation of controller gains at construction.

The paper's gains are diagonal matrices (K_d, α, γ_p) or positive scalars
(κ, Γ).  Each is given as a scalar (the same on every axis), a vector of
diagonal entries, or a diagonal matrix, and stored as its diagonal.  Case 2's
joint damping K_d may also be a full symmetric positive-definite matrix
(:func:`damping_gain`; Theorem 2 needs K_d > 0, not diagonal), which the
default gain rule of other robots uses
(:func:`~cartesian_smc.control.gain_rules.default_gains`).
"""

from __future__ import annotations

import numpy as np

from ..errors import format_value, format_vector

__all__ = ["diagonal_gain", "damping_gain", "positive_scalar", "check_schedule"]


def diagonal_gain(name: str, value, size: int, *, allow_zero: bool = False) -> np.ndarray:
    """The diagonal of a positive-definite diagonal gain matrix.

    Parameters
    ----------
    name : str
        Gain name, used in the error message.
    value : float, array-like of shape (size,) or (size, size)
        The gain.
    size : int
        Dimension of the matrix.
    allow_zero : bool, optional
        Accept zero entries (positive semi-definite).

    Returns
    -------
    ndarray, shape (size,)

    Raises
    ------
    ValueError
        Wrong shape, non-diagonal matrix, non-finite, negative or (unless
        ``allow_zero``) zero entries.
    """
    try:
        raw = np.array(value)
        if np.iscomplexobj(raw):
            raise TypeError
        a = raw.astype(float)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be a finite scalar or {size} real diagonal entries, got "
            f"{format_value(value)}"
        ) from None
    if a.ndim == 2:
        if a.shape != (size, size) or np.any(a != np.diag(np.diag(a))):
            raise ValueError(
                f"{name} must be a diagonal {size}x{size} matrix (the paper's gains are "
                f"diagonal), got {format_value(a.tolist())}"
            )
        a = np.diag(a).copy()
    elif a.ndim == 0:
        a = np.full(size, float(a))
    if a.shape != (size,) or not np.all(np.isfinite(a)):
        raise ValueError(
            f"{name} must be a finite scalar or {size} diagonal entries, got "
            f"{format_value(value)}"
        )
    if np.any(a < 0) or (not allow_zero and np.any(a == 0)):
        kind = "positive semi-definite" if allow_zero else "positive definite"
        raise ValueError(f"{name} must be {kind}: got diagonal {format_vector(a)}")
    return a


def damping_gain(name: str, value, size: int) -> np.ndarray:
    """A positive-definite joint gain: its diagonal, or the full matrix when it has one.

    Parameters
    ----------
    name : str
        Gain name, used in the error message.
    value : float, array-like of shape (size,) or (size, size)
        The gain: as :func:`diagonal_gain`, or a symmetric positive-definite
        matrix with off-diagonal entries.
    size : int
        Dimension of the matrix.

    Returns
    -------
    ndarray, shape (size,) for a diagonal gain, (size, size) otherwise

    Raises
    ------
    ValueError
        What :func:`diagonal_gain` refuses; a matrix that is not symmetric
        (to 1e-12 relative) or not positive definite, with its value.
    """
    a = np.asarray(value, dtype=float) if _is_real_matrix(value) else None
    if a is None or a.shape != (size, size) or np.all(a == np.diag(np.diag(a))):
        return diagonal_gain(name, value, size)
    if not np.all(np.isfinite(a)) or not np.allclose(a, a.T, rtol=1e-12, atol=0.0):
        raise ValueError(
            f"{name} must be a finite symmetric {size}x{size} matrix, got "
            f"{format_value(a.tolist())}"
        )
    lowest = np.linalg.eigvalsh(a)[0]
    if not lowest > 0:
        raise ValueError(
            f"{name} must be positive definite: its smallest eigenvalue is {lowest:g} "
            f"({format_value(a.tolist())})"
        )
    return a


def _is_real_matrix(value) -> bool:
    try:
        raw = np.array(value)
        return raw.ndim == 2 and not np.iscomplexobj(raw) and raw.dtype != object and (
            np.issubdtype(raw.dtype, np.number)
        )
    except (TypeError, ValueError):
        return False


def positive_scalar(name: str, value) -> float:
    """A finite scalar > 0, or ``ValueError`` naming it (one number, not one per axis)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} must be one finite number > 0 (a scalar, not one value per axis), "
            f"got {format_value(value)}"
        ) from None
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def check_schedule(name: str, schedule, size: int, times, allow_zero: bool = False) -> None:
    """Refuse a gain schedule ``schedule(t)`` that is not finite, positive, of shape (size,).

    It is evaluated at ``times`` (s), e.g. the start of the run; with
    ``allow_zero`` a value of 0 is accepted (≥ 0 instead of > 0).

    Raises
    ------
    ValueError
        Naming the gain, the time and the value.
    """
    for t in times:
        value = np.asarray(schedule(t), dtype=float)
        low = value < 0 if allow_zero else value <= 0
        if value.shape != (size,) or not np.all(np.isfinite(value)) or np.any(low):
            raise ValueError(
                f"{name}(t) must return {size} finite values {'≥' if allow_zero else '>'} 0; "
                f"at t = {t:g} s it returned "
                f"{format_value(value.tolist())}"
            )
