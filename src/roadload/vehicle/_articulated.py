"""Linear single-track model of an articulated (frame-steered) vehicle, [Rehnberg2008] figure 10.

[Rehnberg2008] section 4.2: a front and a rear frame (m1, I1 and m2, I2) joined
by a vertical centre joint; the steering system acts as an equivalent torsional spring K_R and
damper C_R about the articulation angle delta (around the set angle 0); one axle per frame with
a linear tyre (cornering stiffness per axle). At a constant forward speed u the linearised
equations give the eigenvalues whose real parts decide stability (after Crolla and Horton): a
complex pair crossing to a positive real part is the oscillatory "snaking" (weaving) mode, a real
eigenvalue crossing zero the divergent "folding" (jack-knife) mode.

Geometry (all along the frames' x axes, m): the front axle ``front_axle_ahead`` of the front
centre of gravity, the joint ``front_joint_behind`` behind it; the rear centre of gravity
``rear_cg_behind_joint`` behind the joint and the rear axle ``rear_axle_behind`` behind that.

State x = [v1, r1, omega, delta]: lateral velocity at the front centre of gravity (m/s), front
yaw rate (rad/s), articulation rate (rad/s) and angle delta = psi1 - psi2 (rad). The rear frame
follows from the joint constraint (its lateral velocity at the joint equals the front frame's,
seen in the rear frame: v2 + e2 r2 = v1 - e1 r1 + u delta) and r2 = r1 - omega. Tyres (ISO,
y left): slip angle alpha = lateral velocity at the axle / u, side force F = -C alpha. The joint
carries no longitudinal force (no drive, no resistance), so the joint side force Y acts equally
on both frames to first order; it is eliminated from the equations.

Equations (E x' = A x): the summed lateral momentum
m1 (v1' + u r1) + m2 (v2' + u r2) = F1 + F2; the front yaw
I1 r1' = l1 F1 - e1 Y - K_R delta - C_R omega with Y = m1 (v1' + u r1) - F1; the rear yaw
I2 r2' = -e2 Y - l2 F2 + K_R delta + C_R omega; delta' = omega.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload._validation import check_non_negative, check_positive
from roadload.errors import InputError

__all__ = ["ArticulatedVehicle", "StabilityScan", "CriticalSpeeds"]

_V1, _R1, _W, _D = range(4)


@dataclass(frozen=True)
class StabilityScan:
    """Eigenvalues over speed: ``eigenvalues[i]`` (4, complex) at ``speeds[i]``; the largest real
    part among the oscillatory (``|Im| > 0``) and among the real eigenvalues (-inf when none), and
    det A, whose sign change marks a real eigenvalue through zero (folding).

    Attributes
    ----------
    speeds : numpy.ndarray
        Forward speeds, m/s, shape ``(n,)``.
    eigenvalues : numpy.ndarray
        Eigenvalues at each speed, 1/s, complex, shape ``(n, 4)``.
    max_real_oscillatory : numpy.ndarray
        Largest real part among the oscillatory eigenvalues at each speed, 1/s, shape ``(n,)``.
    max_real_divergent : numpy.ndarray
        Largest real part among the real eigenvalues at each speed, 1/s (-inf when none), shape ``(n,)``.
    determinant : numpy.ndarray
        det A at each speed, shape ``(n,)``.
    """

    speeds: np.ndarray
    eigenvalues: np.ndarray
    max_real_oscillatory: np.ndarray
    max_real_divergent: np.ndarray
    determinant: np.ndarray


@dataclass(frozen=True)
class CriticalSpeeds:
    """Lowest speeds (m/s) in the searched range at which the snaking (oscillatory) and the
    folding (divergent) modes become unstable; None when they stay stable there.

    Attributes
    ----------
    snaking : float or None
        Lowest unstable speed of the oscillatory snaking mode, m/s; None when stable in the range.
    folding : float or None
        Lowest unstable speed of the divergent folding mode, m/s; None when stable in the range.
    """

    snaking: float | None
    folding: float | None


@dataclass(frozen=True)
class ArticulatedVehicle:
    """Articulated single-track model (Rehnberg2008, figure 10); SI units, per-axle tyre values.

    Parameters
    ----------
    front_mass : float
        Mass m1 of the front frame, kg.
    front_yaw_inertia : float
        Yaw moment of inertia I1 of the front frame about its centre of gravity, kg m^2.
    rear_mass : float
        Mass m2 of the rear frame, kg.
    rear_yaw_inertia : float
        Yaw moment of inertia I2 of the rear frame about its centre of gravity, kg m^2.
    front_axle_ahead : float
        Distance l1 of the front axle ahead of the front centre of gravity, m.
    front_joint_behind : float
        Distance e1 of the centre joint behind the front centre of gravity, m (>= 0).
    rear_cg_behind_joint : float
        Distance e2 of the rear centre of gravity behind the joint, m (>= 0).
    rear_axle_behind : float
        Distance l2 of the rear axle behind the rear centre of gravity, m.
    front_cornering_stiffness : float
        Cornering stiffness C of the front axle (both tyres), N/rad.
    rear_cornering_stiffness : float
        Cornering stiffness C of the rear axle (both tyres), N/rad.
    steering_stiffness : float
        Equivalent torsional stiffness K_R of the steering about the articulation angle, N m/rad (>= 0).
    steering_damping : float
        Equivalent torsional damping C_R of the steering, N m s/rad (>= 0).
    """

    front_mass: float
    front_yaw_inertia: float
    rear_mass: float
    rear_yaw_inertia: float
    front_axle_ahead: float
    front_joint_behind: float
    rear_cg_behind_joint: float
    rear_axle_behind: float
    front_cornering_stiffness: float
    rear_cornering_stiffness: float
    steering_stiffness: float
    steering_damping: float

    def __post_init__(self) -> None:
        check_positive(
            "ArticulatedVehicle",
            front_mass=self.front_mass,
            front_yaw_inertia=self.front_yaw_inertia,
            rear_mass=self.rear_mass,
            rear_yaw_inertia=self.rear_yaw_inertia,
            front_cornering_stiffness=self.front_cornering_stiffness,
            rear_cornering_stiffness=self.rear_cornering_stiffness,
        )
        check_non_negative(
            "ArticulatedVehicle",
            steering_stiffness=self.steering_stiffness,
            steering_damping=self.steering_damping,
            front_joint_behind=self.front_joint_behind,
            rear_cg_behind_joint=self.rear_cg_behind_joint,
        )
        for name in ("front_axle_ahead", "rear_axle_behind"):
            if not np.isfinite(getattr(self, name)):
                raise InputError(f"ArticulatedVehicle: {name} must be finite")

    def matrices(self, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """E and A of E x' = A x at forward speed ``speed`` (m/s, > 0).

        Parameters
        ----------
        speed : float
            Forward speed u, m/s (> 0).
        """
        check_positive("ArticulatedVehicle", speed=speed)
        u = speed
        e = np.eye(4)
        zero = np.zeros(4)
        l1, e1, e2, l2 = (
            self.front_axle_ahead,
            self.front_joint_behind,
            self.rear_cg_behind_joint,
            self.rear_axle_behind,
        )
        # every quantity is (d, s): value = d . x' + s . x
        v1, r1, w, delta = ((zero, e[i]) for i in range(4))
        v1_dot, r1_dot, w_dot, delta_dot = ((e[i], zero) for i in range(4))

        def lin(*terms):
            d = sum(c * t[0] for c, t in terms)
            s = sum(c * t[1] for c, t in terms)
            return d + zero, s + zero

        r2 = lin((1, r1), (-1, w))
        v2 = lin((1, v1), (-e1, r1), (u, delta), (-e2, r2))
        v2_dot = lin((1, v1_dot), (-(e1 + e2), r1_dot), (e2, w_dot), (u, w))
        r2_dot = lin((1, r1_dot), (-1, w_dot))
        f1 = lin((-self.front_cornering_stiffness / u, v1), (-self.front_cornering_stiffness * l1 / u, r1))
        f2 = lin((-self.rear_cornering_stiffness / u, v2), (self.rear_cornering_stiffness * l2 / u, r2))
        joint = lin((self.front_mass, v1_dot), (self.front_mass * u, r1), (-1, f1))
        steer = lin((self.steering_stiffness, delta), (self.steering_damping, w))
        equations = [
            lin(
                (self.front_mass, v1_dot),
                (self.front_mass * u, r1),
                (self.rear_mass, v2_dot),
                (self.rear_mass * u, r2),
                (-1, f1),
                (-1, f2),
            ),
            lin((self.front_yaw_inertia, r1_dot), (-l1, f1), (e1, joint), (1, steer)),
            lin((self.rear_yaw_inertia, r2_dot), (e2, joint), (l2, f2), (-1, steer)),
            lin((1, delta_dot), (-1, w)),
        ]
        big_e = np.array([eq[0] for eq in equations])
        big_a = -np.array([eq[1] for eq in equations])
        return big_e, big_a

    def state_matrix(self, speed: float) -> np.ndarray:
        """x' = A(u) x with x = [v1, r1, omega, delta].

        Parameters
        ----------
        speed : float
            Forward speed u, m/s (> 0).
        """
        big_e, big_a = self.matrices(speed)
        return np.linalg.solve(big_e, big_a)

    def eigenvalues(self, speed: float) -> np.ndarray:
        """Eigenvalues (1/s) at ``speed``, sorted by real part, largest first.

        Parameters
        ----------
        speed : float
            Forward speed u, m/s (> 0).
        """
        lam = np.linalg.eigvals(self.state_matrix(speed))
        return lam[np.argsort(-lam.real)]

    @staticmethod
    def _split(lam: np.ndarray) -> tuple[float, float]:
        scale = max(1.0, float(np.max(np.abs(lam))))
        oscillatory = np.abs(lam.imag) > 1e-9 * scale
        osc = float(np.max(lam.real[oscillatory])) if np.any(oscillatory) else -np.inf
        div = float(np.max(lam.real[~oscillatory])) if np.any(~oscillatory) else -np.inf
        return osc, div

    def scan(self, speeds) -> StabilityScan:
        """Eigenvalues and the largest real parts of each mode class over ``speeds`` (m/s).

        Parameters
        ----------
        speeds : array_like of float
            Forward speeds, m/s (> 0), shape ``(n,)``.
        """
        speeds = np.asarray(speeds, dtype=np.float64)
        if speeds.ndim != 1 or speeds.size == 0 or np.any(~(speeds > 0.0)):
            raise InputError("ArticulatedVehicle.scan: speeds must be a 1-D array of values > 0 m/s")
        lam = np.array([self.eigenvalues(u) for u in speeds])
        split = np.array([self._split(row) for row in lam])
        det = np.array([np.linalg.det(self.state_matrix(u)) for u in speeds])
        return StabilityScan(speeds, lam, split[:, 0], split[:, 1], det)

    def critical_speeds(
        self, max_speed: float, *, min_speed: float = 0.1, samples: int = 200, tolerance: float = 1e-6
    ) -> CriticalSpeeds:
        """Lowest speeds in [min_speed, max_speed] where the snaking and the folding mode turn
        unstable, to ``tolerance`` (m/s).

        Snaking: the largest real part of the complex (oscillatory) eigenvalues turns positive.
        Folding: a real eigenvalue crosses zero, i.e. det A(u) changes sign. Both found by a grid
        scan for the first sign change, then bisection on that sign.

        Parameters
        ----------
        max_speed : float
            Upper end of the searched range, m/s.
        min_speed : float
            Lower end of the searched range, m/s (> 0).
        samples : int
            Speeds of the grid scan before the bisection (>= 2).
        tolerance : float
            Width to which the bisection narrows each critical speed, m/s.
        """
        check_positive("ArticulatedVehicle.critical_speeds", max_speed=max_speed, min_speed=min_speed)
        if not max_speed > min_speed or samples < 2:
            raise InputError(
                "ArticulatedVehicle.critical_speeds: need max_speed > min_speed and samples >= 2"
            )
        grid = np.linspace(min_speed, max_speed, samples)

        def snaking(u):
            return self._split(self.eigenvalues(u))[0] > 0.0

        def folding(u):
            # a real eigenvalue through zero flips the sign of det A (complex pairs give
            # |lambda|^2 > 0); an unstable complex pair that splits into two positive real
            # eigenvalues does not, and is not a folding mode
            return np.linalg.det(self.state_matrix(u)) < 0.0

        return CriticalSpeeds(
            snaking=_first_crossing(snaking, grid, tolerance),
            folding=_first_crossing(folding, grid, tolerance),
        )


def _first_crossing(unstable, grid: np.ndarray, tolerance: float) -> float | None:
    """Lowest grid speed interval where ``unstable`` turns True, refined by bisection."""
    flags = [unstable(u) for u in grid]
    if flags[0]:
        return float(grid[0])
    first = next((i for i, flag in enumerate(flags) if flag), None)
    if first is None:
        return None
    lo, hi = grid[first - 1], grid[first]
    while hi - lo > tolerance:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if unstable(mid) else (mid, hi)
    return float(0.5 * (lo + hi))
