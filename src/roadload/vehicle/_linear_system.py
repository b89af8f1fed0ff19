"""Second-order linear models M q'' + C q' + K q = K_w w + C_w w': modes and frequency response.

Shared by the half car and the full car. The road displacement inputs w enter through the tyre
springs and dampers (K_w, C_w).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import linalg

from roadload.errors import InputError, ModelError

__all__ = [
    "Modes",
    "StateSpace",
    "undamped_modes",
    "frequency_response_matrix",
    "state_matrix",
    "state_space",
]


@dataclass(frozen=True)
class Modes:
    """Undamped normal modes.

    Attributes
    ----------
    frequencies : ndarray (n,)
        Natural frequencies (Hz), ascending.
    shapes : ndarray (n, n)
        Mode shapes as columns, mass normalised (phi^T M phi = I), largest component positive.
    names : tuple of str
        Coordinate names of the rows of ``shapes``.
    """

    frequencies: np.ndarray
    shapes: np.ndarray
    names: tuple[str, ...]


def undamped_modes(mass: np.ndarray, stiffness: np.ndarray, names: tuple[str, ...]) -> Modes:
    """Solve K phi = omega^2 M phi (symmetric, M positive definite)."""
    try:
        omega2, shapes = linalg.eigh(stiffness, mass)
    except linalg.LinAlgError as exc:
        raise ModelError(f"mass matrix is not positive definite: {exc}") from exc
    if np.any(omega2 < -1e-9 * max(1.0, float(np.max(np.abs(omega2))))):
        raise ModelError("stiffness matrix is not positive semi-definite: a spring is negative")
    for j in range(shapes.shape[1]):
        if shapes[np.argmax(np.abs(shapes[:, j])), j] < 0:
            shapes[:, j] *= -1.0
    return Modes(np.sqrt(np.maximum(omega2, 0.0)) / (2.0 * np.pi), shapes, names)


def frequency_response_matrix(
    mass: np.ndarray,
    damping: np.ndarray,
    stiffness: np.ndarray,
    input_stiffness: np.ndarray,
    input_damping: np.ndarray,
    frequency,
) -> np.ndarray:
    """H(f) = (K - w^2 M + i w C)^-1 (K_w + i w C_w), shape (len(f), n_dof, n_inputs)."""
    f = np.atleast_1d(np.asarray(frequency, dtype=np.float64))
    if f.ndim != 1 or not np.all(np.isfinite(f)) or np.any(f < 0.0):
        raise InputError("frequency must be a 1-D array of finite values >= 0 Hz")
    w = 2.0 * np.pi * f[:, None, None]
    dyn = stiffness[None] - w**2 * mass[None] + 1j * w * damping[None]
    rhs = input_stiffness[None] + 1j * w * input_damping[None]
    return np.linalg.solve(dyn, rhs)


@dataclass(frozen=True)
class StateSpace:
    """x' = A x + B u, y = C x + D u with x = [q, q'], u = [w, w'] (road heights then their
    rates) and y = q; ``states``, ``inputs``, ``outputs`` name the rows/columns.

    Attributes
    ----------
    a : numpy.ndarray
        State matrix A, shape ``(2 n, 2 n)`` for n coordinates.
    b : numpy.ndarray
        Input matrix B, shape ``(2 n, 2 m)`` for m road inputs.
    c : numpy.ndarray
        Output matrix C, shape ``(n, 2 n)`` (the outputs are the coordinates q).
    d : numpy.ndarray
        Feed-through matrix D (zero), shape ``(n, 2 m)``.
    states : tuple of str
        Names of the states: the coordinates, then ``<name>_rate``.
    inputs : tuple of str
        Names of the inputs: the road heights (m), then their rates (m/s).
    outputs : tuple of str
        Names of the outputs (the coordinates; m or rad).
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]


def state_space(
    mass: np.ndarray,
    damping: np.ndarray,
    stiffness: np.ndarray,
    input_stiffness: np.ndarray,
    input_damping: np.ndarray,
    coordinates: tuple[str, ...],
    input_names: tuple[str, ...],
) -> StateSpace:
    """First-order form of M q'' + C q' + K q = K_w w + C_w w'."""
    n, m = mass.shape[0], input_stiffness.shape[1]
    m_inv = np.linalg.inv(mass)
    b = np.vstack([np.zeros((n, 2 * m)), m_inv @ np.hstack([input_stiffness, input_damping])])
    c = np.hstack([np.eye(n), np.zeros((n, n))])
    states = coordinates + tuple(f"{name}_rate" for name in coordinates)
    inputs = input_names + tuple(f"{name}_rate" for name in input_names)
    return StateSpace(
        state_matrix(mass, damping, stiffness), b, c, np.zeros((n, 2 * m)), states, inputs, coordinates
    )


def state_matrix(mass: np.ndarray, damping: np.ndarray, stiffness: np.ndarray) -> np.ndarray:
    """First-order form x' = A x with x = [q, q']."""
    n = mass.shape[0]
    m_inv = np.linalg.inv(mass)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-m_inv @ stiffness, -m_inv @ damping]])
