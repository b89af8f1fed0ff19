"""Half vehicle (pitch-plane) model: bounce and pitch, with or without unsprung masses.

[Rehnberg2008] section 4.1, figure 8: a rigid body of mass m and pitch inertia
Iyy on a front and a rear suspension (spring k, damper c), the centre of gravity a = lambda L
behind the front axle and b = (1 - lambda) L ahead of the rear axle. Optionally an unsprung mass
per axle on a tyre spring (figure 7). The road is one track seen by the front wheel and, a
wheelbase delay L / v later, by the rear wheel.

Coordinates (ISO 8855): body heave z up at the centre of gravity, pitch theta about the y axis
(y left, so a positive theta lowers the nose); a body point x ahead of the centre of gravity
moves z - x theta. All values are per axle (both wheels together).

The dynamic index DI = (Iyy / m) / (a b) (Rehnberg2008, eq. 2) tells whether the front and rear ends
move independently (DI = 1: pitch nodes at the axles).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload._validation import check_non_negative, check_positive
from roadload.errors import InputError
from roadload.vehicle._linear_system import (
    Modes,
    StateSpace,
    frequency_response_matrix,
    state_space,
    undamped_modes,
)
from roadload.vehicle._olley import OlleyRule, olley_check

__all__ = ["HalfCar", "BodyModes", "dynamic_index"]


def dynamic_index(pitch_inertia: float, mass: float, cg_to_front: float, cg_to_rear: float) -> float:
    """DI = (Iyy / m) / (a b), [Rehnberg2008] eq. 2 (a = lambda L, b = (1 - lambda) L).

    Parameters
    ----------
    pitch_inertia : float
        Body pitch moment of inertia Iyy about the centre of gravity, kg m^2 (> 0).
    mass : float
        Body (sprung) mass m, kg (> 0).
    cg_to_front : float
        Distance a from the centre of gravity to the front axle, m (> 0).
    cg_to_rear : float
        Distance b from the centre of gravity to the rear axle, m (> 0).
    """
    check_positive(
        "dynamic_index",
        pitch_inertia=pitch_inertia,
        mass=mass,
        cg_to_front=cg_to_front,
        cg_to_rear=cg_to_rear,
    )
    return (pitch_inertia / mass) / (cg_to_front * cg_to_rear)


@dataclass(frozen=True)
class BodyModes:
    """The two body modes of the half car, told apart by their nodes.

    ``*_node`` is the position x (m, forward of the centre of gravity) of the point that does not
    move in that mode (inf for pure heave). The pitch mode is the one whose node lies nearer to
    the centre of gravity.

    Attributes
    ----------
    bounce_frequency : float
        Undamped frequency of the bounce mode, Hz.
    pitch_frequency : float
        Undamped frequency of the pitch mode, Hz.
    bounce_node : float
        Node x of the bounce mode, m forward of the centre of gravity (inf for pure heave).
    pitch_node : float
        Node x of the pitch mode, m forward of the centre of gravity.
    """

    bounce_frequency: float
    pitch_frequency: float
    bounce_node: float
    pitch_node: float


@dataclass(frozen=True)
class HalfCar:
    """Pitch-plane model; per-axle values, SI units.

    Parameters
    ----------
    sprung_mass, pitch_inertia : float
        m (kg) and Iyy (kg m^2) of the body.
    cg_to_front, cg_to_rear : float
        a and b (m); wheelbase L = a + b.
    front_stiffness, rear_stiffness : float
        Suspension springs k_f, k_r (N/m per axle).
    front_damping, rear_damping : float
        Suspension dampers c_f, c_r (N s/m per axle).
    front_unsprung_mass, rear_unsprung_mass : float or None
        Axle masses (kg); None for the 2-DOF model in which the suspension springs stand on the
        road.
    front_tyre_stiffness, rear_tyre_stiffness, front_tyre_damping, rear_tyre_damping : float
        Tyre spring and damper per axle; needed with unsprung masses.
    """

    sprung_mass: float
    pitch_inertia: float
    cg_to_front: float
    cg_to_rear: float
    front_stiffness: float
    rear_stiffness: float
    front_damping: float = 0.0
    rear_damping: float = 0.0
    front_unsprung_mass: float | None = None
    rear_unsprung_mass: float | None = None
    front_tyre_stiffness: float | None = None
    rear_tyre_stiffness: float | None = None
    front_tyre_damping: float = 0.0
    rear_tyre_damping: float = 0.0

    def __post_init__(self) -> None:
        check_positive(
            "HalfCar",
            sprung_mass=self.sprung_mass,
            pitch_inertia=self.pitch_inertia,
            cg_to_front=self.cg_to_front,
            cg_to_rear=self.cg_to_rear,
            front_stiffness=self.front_stiffness,
            rear_stiffness=self.rear_stiffness,
        )
        check_non_negative(
            "HalfCar",
            front_damping=self.front_damping,
            rear_damping=self.rear_damping,
            front_tyre_damping=self.front_tyre_damping,
            rear_tyre_damping=self.rear_tyre_damping,
        )
        unsprung = (self.front_unsprung_mass, self.rear_unsprung_mass)
        tyres = (self.front_tyre_stiffness, self.rear_tyre_stiffness)
        if any(u is None for u in unsprung) != all(u is None for u in unsprung):
            raise InputError("HalfCar: give both front_unsprung_mass and rear_unsprung_mass, or neither")
        if self.with_unsprung:
            check_positive("HalfCar", front_unsprung_mass=unsprung[0], rear_unsprung_mass=unsprung[1])
            if any(t is None for t in tyres):
                raise InputError("HalfCar: unsprung masses need front_tyre_stiffness and rear_tyre_stiffness")
            check_positive("HalfCar", front_tyre_stiffness=tyres[0], rear_tyre_stiffness=tyres[1])
        elif any(t is not None for t in tyres):
            raise InputError(
                "HalfCar: tyre stiffness without unsprung masses; give the masses, or give the series "
                "ride rate k_s k_t / (k_s + k_t) as the suspension stiffness"
            )

    # -- properties ------------------------------------------------------------------------
    @property
    def with_unsprung(self) -> bool:
        return self.front_unsprung_mass is not None

    @property
    def wheelbase(self) -> float:
        return self.cg_to_front + self.cg_to_rear

    @property
    def dynamic_index(self) -> float:
        """DI = (Iyy / m) / (a b), [Rehnberg2008] eq. 2."""
        return dynamic_index(self.pitch_inertia, self.sprung_mass, self.cg_to_front, self.cg_to_rear)

    @property
    def coordinates(self) -> tuple[str, ...]:
        base = ("z", "pitch")
        return base + ("z_unsprung_front", "z_unsprung_rear") if self.with_unsprung else base

    # -- matrices --------------------------------------------------------------------------
    def mass_matrix(self) -> np.ndarray:
        diag = [self.sprung_mass, self.pitch_inertia]
        if self.with_unsprung:
            diag += [self.front_unsprung_mass, self.rear_unsprung_mass]
        return np.diag(diag)

    def _assemble(self, front: float, rear: float, tyre_front: float, tyre_rear: float):
        """Matrix of a set of front/rear suspension and tyre elements (springs or dampers)."""
        a, b = self.cg_to_front, self.cg_to_rear
        # suspension elongation vectors: body point over the axle minus axle (or road)
        g_front = np.array([1.0, -a, -1.0, 0.0])
        g_rear = np.array([1.0, b, 0.0, -1.0])
        n = 4 if self.with_unsprung else 2
        g_front, g_rear = g_front[:n], g_rear[:n]
        matrix = front * np.outer(g_front, g_front) + rear * np.outer(g_rear, g_rear)
        inputs = np.zeros((n, 2))
        if self.with_unsprung:
            matrix[2, 2] += tyre_front
            matrix[3, 3] += tyre_rear
            inputs[2, 0] = tyre_front
            inputs[3, 1] = tyre_rear
        else:
            inputs[:, 0] = front * g_front
            inputs[:, 1] = rear * g_rear
        return matrix, inputs

    def stiffness_matrix(self) -> np.ndarray:
        return self._stiffness()[0]

    def damping_matrix(self) -> np.ndarray:
        return self._damping()[0]

    def _stiffness(self):
        return self._assemble(
            self.front_stiffness,
            self.rear_stiffness,
            self.front_tyre_stiffness or 0.0,
            self.rear_tyre_stiffness or 0.0,
        )

    def _damping(self):
        return self._assemble(
            self.front_damping, self.rear_damping, self.front_tyre_damping, self.rear_tyre_damping
        )

    # -- analysis --------------------------------------------------------------------------
    def modes(self) -> Modes:
        """Undamped natural frequencies (Hz) and mode shapes."""
        return undamped_modes(self.mass_matrix(), self.stiffness_matrix(), self.coordinates)

    def body_modes(self) -> BodyModes:
        """Bounce and pitch: the two lowest modes (the body modes), identified by their nodes."""
        modes = self.modes()
        nodes = []
        for j in (0, 1):
            z, theta = modes.shapes[0, j], modes.shapes[1, j]
            nodes.append(np.inf if theta == 0.0 else z / theta)
        pitch = 0 if abs(nodes[0]) < abs(nodes[1]) else 1
        bounce = 1 - pitch
        return BodyModes(
            bounce_frequency=float(modes.frequencies[bounce]),
            pitch_frequency=float(modes.frequencies[pitch]),
            bounce_node=float(nodes[bounce]),
            pitch_node=float(nodes[pitch]),
        )

    def end_frequencies(self) -> tuple[float, float]:
        """Front and rear ride frequencies (Hz) of the independent-ends model (Rehnberg2008, fig. 7b):
        sqrt(k / m_end) / 2 pi with m_front = m b / L, m_rear = m a / L and the ride rate
        k_s k_t / (k_s + k_t) when tyres are modelled."""

        def rate(k, kt):
            return k if kt is None else k * kt / (k + kt)

        m_front = self.sprung_mass * self.cg_to_rear / self.wheelbase
        m_rear = self.sprung_mass * self.cg_to_front / self.wheelbase
        f_front = np.sqrt(rate(self.front_stiffness, self.front_tyre_stiffness) / m_front) / (2 * np.pi)
        f_rear = np.sqrt(rate(self.rear_stiffness, self.rear_tyre_stiffness) / m_rear) / (2 * np.pi)
        return float(f_front), float(f_rear)

    def olley_check(self, roll_frequency: float | None = None) -> list[OlleyRule]:
        """Olley's ride rules (Rehnberg2008, section 4.1) on this car's body and end frequencies.

        Parameters
        ----------
        roll_frequency : float, optional
            Body roll frequency, Hz, from another model; given, it enters the limits and the roll rule.
        """
        modes = self.body_modes()
        f_front, f_rear = self.end_frequencies()
        return olley_check(
            modes.bounce_frequency,
            modes.pitch_frequency,
            front_frequency=f_front,
            rear_frequency=f_rear,
            roll_frequency=roll_frequency,
        )

    def state_space(self) -> StateSpace:
        """x' = A x + B u with x = [q, q'], u = [w_front, w_rear, w_front', w_rear'] (road heights
        under the front and rear wheels and their rates), y = q."""
        k, k_in = self._stiffness()
        c, c_in = self._damping()
        return state_space(self.mass_matrix(), c, k, k_in, c_in, self.coordinates, ("w_front", "w_rear"))

    def frequency_response(self, frequency, speed: float) -> dict[str, np.ndarray]:
        """Complex response to a unit road height seen by the front wheel and, L / v later, by the
        rear wheel (the wheelbase filter of the flat-ride analysis, [Rehnberg2008] figure 9).

        Parameters
        ----------
        frequency : array
            Frequencies (Hz).
        speed : float
            Forward speed v (m/s), > 0.

        Returns
        -------
        dict
            ``z`` (m/m), ``pitch`` (rad/m), ``z_front`` and ``z_rear`` (the body over each axle,
            m/m) and, with unsprung masses, ``z_unsprung_front``, ``z_unsprung_rear``.
        """
        check_positive("HalfCar.frequency_response", speed=speed)
        f = np.atleast_1d(np.asarray(frequency, dtype=np.float64))
        k, k_in = self._stiffness()
        c, c_in = self._damping()
        h = frequency_response_matrix(self.mass_matrix(), c, k, k_in, c_in, f)
        delay = np.exp(-2j * np.pi * f * self.wheelbase / speed)
        q = h[:, :, 0] + h[:, :, 1] * delay[:, None]
        out = {
            "z": q[:, 0],
            "pitch": q[:, 1],
            "z_front": q[:, 0] - self.cg_to_front * q[:, 1],
            "z_rear": q[:, 0] + self.cg_to_rear * q[:, 1],
        }
        if self.with_unsprung:
            out["z_unsprung_front"] = q[:, 2]
            out["z_unsprung_rear"] = q[:, 3]
        return out

    def response_psd(self, frequency, speed: float, road_psd) -> dict[str, np.ndarray]:
        """Auto-PSD of every output of :meth:`frequency_response` for a random road of one-track
        displacement PSD ``road_psd`` (m^2/Hz in the time domain, at ``frequency``): ``|H|^2`` S.

        Accelerations follow as (2 pi f)^4 times the displacement PSD.

        Parameters
        ----------
        frequency : float or array_like of float
            Temporal frequencies, Hz.
        speed : float
            Forward speed v, m/s (> 0).
        road_psd : float or array_like of float
            One-track road displacement PSD in the time domain, m^2/Hz, at ``frequency``.
        """
        f = np.atleast_1d(np.asarray(frequency, dtype=np.float64))
        psd = np.broadcast_to(np.asarray(road_psd, dtype=np.float64), f.shape)
        if np.any(psd < 0.0) or not np.all(np.isfinite(psd)):
            raise InputError("HalfCar.response_psd: road_psd must be finite and >= 0")
        return {name: np.abs(h) ** 2 * psd for name, h in self.frequency_response(f, speed).items()}
