"""Modes of the quarter car: exact eigen-analysis, the undamped closed form and the classic estimates."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MODE_NAMES = ("body", "wheel_hop")


@dataclass(frozen=True)
class Mode:
    """One vibration mode of the quarter car.

    Attributes
    ----------
    name : str
        ``'body'`` (the lower mode) or ``'wheel_hop'`` (the higher one).
    undamped_frequency : float
        Natural frequency of the same car with c = c_t = 0, Hz (closed form, :func:`undamped_frequencies`).
    natural_frequency : float
        ``|lambda| / (2 pi)`` of the damped eigenvalue pair, Hz.
    damped_frequency : float
        Im(lambda) / (2 pi), Hz; 0 for an overdamped (real) pair.
    damping_ratio : float
        ``-Re(lambda) / |lambda|`` (for a real pair: -(l1 + l2) / (2 sqrt(l1 l2))).
    eigenvalue : complex
        The eigenvalue with Im >= 0 (for a real pair, the slower root), rad/s.
    """

    name: str
    undamped_frequency: float
    natural_frequency: float
    damped_frequency: float
    damping_ratio: float
    eigenvalue: complex

    def as_dict(self) -> dict[str, float | str]:
        return {
            "name": self.name,
            "undamped_frequency": self.undamped_frequency,
            "natural_frequency": self.natural_frequency,
            "damped_frequency": self.damped_frequency,
            "damping_ratio": self.damping_ratio,
        }


def undamped_frequencies(sprung_mass: float, unsprung_mass: float, spring_stiffness: float,
                         tyre_stiffness: float) -> tuple[float, float]:
    """Exact natural frequencies [Hz] of the undamped 2-DOF quarter car, low then high.

    With c = 0 and s^2 = -omega^2 the denominator of [Kaka] eq. 3 is the quadratic in omega^2
    ``m1 m2 w^4 - [k1 m2 + (m1 + m2) k2] w^2 + k1 k2 = 0`` (m1 wheel, m2 body, k1 tyre, k2 spring),
    whose roots are ``w^2 = (b -+ sqrt(b^2 - 4 m1 m2 k1 k2)) / (2 m1 m2)``. The small root is
    taken as ``2 k1 k2 / (b + sqrt(...))`` to avoid cancellation.

    Parameters
    ----------
    sprung_mass : float
        Body mass m2 carried by the corner, kg.
    unsprung_mass : float
        Wheel (unsprung) mass m1, kg.
    spring_stiffness : float
        Suspension spring rate k2, N/m.
    tyre_stiffness : float
        Vertical tyre stiffness k1, N/m.
    """
    m1, m2, k1, k2 = unsprung_mass, sprung_mass, tyre_stiffness, spring_stiffness
    a = m1 * m2
    b = k1 * m2 + (m1 + m2) * k2
    c = k1 * k2
    root = math.sqrt(b * b - 4.0 * a * c)
    w2_high = (b + root) / (2.0 * a)
    w2_low = 2.0 * c / (b + root)
    return math.sqrt(w2_low) / (2.0 * math.pi), math.sqrt(w2_high) / (2.0 * math.pi)


def approximate_frequencies(sprung_mass: float, unsprung_mass: float, spring_stiffness: float,
                            tyre_stiffness: float) -> tuple[float, float]:
    """The classic decoupled estimates [Hz], for comparison only.

    Body ("ride") frequency of the sprung mass on spring and tyre in series,
    ``sqrt(k k_t / (k + k_t) / m_s) / 2 pi``; wheel-hop frequency of the unsprung mass between
    spring and tyre with the body held still, ``sqrt((k + k_t) / m_u) / 2 pi`` (Gillespie,
    *Fundamentals of Vehicle Dynamics*, 1992, ch. 5; Wong, *Theory of Ground Vehicles*, ch. 7).
    They approach :func:`undamped_frequencies` as m_u/m_s and k/k_t go to zero.

    Parameters
    ----------
    sprung_mass : float
        Body mass m_s carried by the corner, kg.
    unsprung_mass : float
        Wheel (unsprung) mass m_u, kg.
    spring_stiffness : float
        Suspension spring rate k, N/m.
    tyre_stiffness : float
        Vertical tyre stiffness k_t, N/m.
    """
    k_series = spring_stiffness * tyre_stiffness / (spring_stiffness + tyre_stiffness)
    body = math.sqrt(k_series / sprung_mass) / (2.0 * math.pi)
    wheel = math.sqrt((spring_stiffness + tyre_stiffness) / unsprung_mass) / (2.0 * math.pi)
    return body, wheel


def approximate_damping_ratios(sprung_mass: float, unsprung_mass: float, spring_stiffness: float,
                               damping: float, tyre_stiffness: float) -> tuple[float, float]:
    """Decoupled damping-ratio estimates (body, wheel hop), for comparison only.

    Body on its spring, ``c / (2 sqrt(k m_s))``; wheel between spring and tyre with the body
    held still, ``c / (2 sqrt((k + k_t) m_u))`` (Gillespie, ch. 5).

    Parameters
    ----------
    sprung_mass : float
        Body mass m_s carried by the corner, kg.
    unsprung_mass : float
        Wheel (unsprung) mass m_u, kg.
    spring_stiffness : float
        Suspension spring rate k, N/m.
    damping : float
        Damper coefficient c, N s/m.
    tyre_stiffness : float
        Vertical tyre stiffness k_t, N/m.
    """
    body = damping / (2.0 * math.sqrt(spring_stiffness * sprung_mass))
    wheel = damping / (2.0 * math.sqrt((spring_stiffness + tyre_stiffness) * unsprung_mass))
    return body, wheel


def modes_from_eigenvalues(eigenvalues: np.ndarray, undamped: tuple[float, float]) -> tuple[Mode, Mode]:
    """Group four eigenvalues into the two modes, sorted by natural frequency.

    Complex-conjugate pairs are one mode each; real eigenvalues (an overdamped mode) are paired in
    order of magnitude.
    """
    lam = np.asarray(eigenvalues, dtype=complex)
    scale = max(float(np.abs(lam).max()), 1.0)
    is_real = np.abs(lam.imag) <= 1e-12 * scale
    upper = lam[~is_real & (lam.imag > 0)]
    pairs: list[tuple[complex, complex]] = [(complex(v), complex(np.conj(v))) for v in upper]
    reals = sorted(lam[is_real].real, key=abs)
    pairs += [(complex(reals[i]), complex(reals[i + 1])) for i in range(0, len(reals) - 1, 2)]
    modes = []
    for first, second in pairs:
        omega_n = math.sqrt(abs(first * second))
        zeta = -(first + second).real / (2.0 * omega_n)
        modes.append((omega_n, zeta, abs(first.imag), first))
    modes.sort(key=lambda item: item[0])
    return tuple(
        Mode(name, f_undamped, omega_n / (2 * math.pi), omega_d / (2 * math.pi), zeta, lam0)
        for name, f_undamped, (omega_n, zeta, omega_d, lam0) in zip(MODE_NAMES, undamped, modes, strict=True)
    )
