"""Full vehicle ride model: heave, pitch, roll and four unsprung masses, anti-roll bars.

Seven degrees of freedom q = [z, pitch, roll, z_fl, z_fr, z_rl, z_rr] (ISO 8855: x forward,
y left, z up; pitch theta about y, roll phi about x). A body point (x, y) from the centre of
gravity moves z - x theta + y phi. Each corner has a suspension spring and damper between the
body point over the wheel and the wheel, and a tyre spring and damper to the road. An anti-roll
bar of roll stiffness K_arb (N m/rad) per axle adds the energy K_arb / 2 ((d_l - d_r) / t)^2
with d the suspension deflections of the left and right wheels and t the track.

Road inputs: four corner heights w = [w_fl, w_fr, w_rl, w_rr]. For a random road, the left and
right tracks have the same one-track PSD S(f) and a cross-spectrum coh(f) S(f) (coh = 1:
identical tracks, 0: independent); the rear wheels see the front wheels' track L / v later.
[Rehnberg2008] section 4.1 (ride models) and 4.5 (terrain) behind it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from roadload._validation import check_non_negative, check_positive
from roadload.errors import InputError, ModelError
from roadload.vehicle._linear_system import (
    Modes,
    StateSpace,
    frequency_response_matrix,
    state_space,
    undamped_modes,
)
from roadload.vehicle._olley import OlleyRule, olley_check

__all__ = ["FullCar", "CORNERS"]

CORNERS = ("fl", "fr", "rl", "rr")
COORDINATES = ("z", "pitch", "roll", "z_fl", "z_fr", "z_rl", "z_rr")


@dataclass(frozen=True)
class FullCar:
    """Seven-DOF ride model; values per wheel (springs, dampers, unsprung masses, tyres), SI.

    ``front_antiroll_stiffness`` and ``rear_antiroll_stiffness`` are the bars' roll stiffness
    in N m/rad (0: no bar).

    Parameters
    ----------
    sprung_mass : float
        Body mass m, kg.
    pitch_inertia : float
        Body pitch moment of inertia Iyy about the centre of gravity, kg m^2.
    roll_inertia : float
        Body roll moment of inertia Ixx about the centre of gravity, kg m^2.
    cg_to_front : float
        Distance a from the centre of gravity to the front axle, m.
    cg_to_rear : float
        Distance b from the centre of gravity to the rear axle, m; wheelbase L = a + b.
    front_track : float
        Front track width, m (the wheels sit at y = +-track / 2).
    rear_track : float
        Rear track width, m.
    front_stiffness : float
        Suspension spring rate of each front wheel, N/m.
    rear_stiffness : float
        Suspension spring rate of each rear wheel, N/m.
    front_damping : float
        Suspension damper coefficient of each front wheel, N s/m.
    rear_damping : float
        Suspension damper coefficient of each rear wheel, N s/m.
    front_unsprung_mass : float
        Unsprung mass of each front wheel, kg.
    rear_unsprung_mass : float
        Unsprung mass of each rear wheel, kg.
    front_tyre_stiffness : float
        Vertical stiffness of each front tyre, N/m.
    rear_tyre_stiffness : float
        Vertical stiffness of each rear tyre, N/m.
    front_tyre_damping : float
        Vertical damping of each front tyre, N s/m.
    rear_tyre_damping : float
        Vertical damping of each rear tyre, N s/m.
    front_antiroll_stiffness : float
        Roll stiffness of the front anti-roll bar, N m/rad (0: no bar).
    rear_antiroll_stiffness : float
        Roll stiffness of the rear anti-roll bar, N m/rad (0: no bar).
    """

    sprung_mass: float
    pitch_inertia: float
    roll_inertia: float
    cg_to_front: float
    cg_to_rear: float
    front_track: float
    rear_track: float
    front_stiffness: float
    rear_stiffness: float
    front_damping: float
    rear_damping: float
    front_unsprung_mass: float
    rear_unsprung_mass: float
    front_tyre_stiffness: float
    rear_tyre_stiffness: float
    front_tyre_damping: float = 0.0
    rear_tyre_damping: float = 0.0
    front_antiroll_stiffness: float = 0.0
    rear_antiroll_stiffness: float = 0.0

    def __post_init__(self) -> None:
        check_positive(
            "FullCar",
            sprung_mass=self.sprung_mass,
            pitch_inertia=self.pitch_inertia,
            roll_inertia=self.roll_inertia,
            cg_to_front=self.cg_to_front,
            cg_to_rear=self.cg_to_rear,
            front_track=self.front_track,
            rear_track=self.rear_track,
            front_stiffness=self.front_stiffness,
            rear_stiffness=self.rear_stiffness,
            front_unsprung_mass=self.front_unsprung_mass,
            rear_unsprung_mass=self.rear_unsprung_mass,
            front_tyre_stiffness=self.front_tyre_stiffness,
            rear_tyre_stiffness=self.rear_tyre_stiffness,
        )
        check_non_negative(
            "FullCar",
            front_damping=self.front_damping,
            rear_damping=self.rear_damping,
            front_tyre_damping=self.front_tyre_damping,
            rear_tyre_damping=self.rear_tyre_damping,
            front_antiroll_stiffness=self.front_antiroll_stiffness,
            rear_antiroll_stiffness=self.rear_antiroll_stiffness,
        )

    coordinates = COORDINATES

    @property
    def wheelbase(self) -> float:
        return self.cg_to_front + self.cg_to_rear

    def _corner_vectors(self) -> np.ndarray:
        """Suspension deflection vectors g_i (body point over wheel i minus wheel i), (4, 7)."""
        a, b = self.cg_to_front, self.cg_to_rear
        xy = [
            (a, 0.5 * self.front_track),
            (a, -0.5 * self.front_track),
            (-b, 0.5 * self.rear_track),
            (-b, -0.5 * self.rear_track),
        ]
        g = np.zeros((4, 7))
        for i, (x, y) in enumerate(xy):
            g[i, :3] = (1.0, -x, y)
            g[i, 3 + i] = -1.0
        return g

    def mass_matrix(self) -> np.ndarray:
        mu_f, mu_r = self.front_unsprung_mass, self.rear_unsprung_mass
        return np.diag([self.sprung_mass, self.pitch_inertia, self.roll_inertia, mu_f, mu_f, mu_r, mu_r])

    def _assemble(self, front, rear, tyre_front, tyre_rear, bar_front=0.0, bar_rear=0.0):
        g = self._corner_vectors()
        per_corner = (front, front, rear, rear)
        matrix = sum(k * np.outer(gi, gi) for k, gi in zip(per_corner, g, strict=True))
        for bar, (left, right), track in (
            (bar_front, (0, 1), self.front_track),
            (bar_rear, (2, 3), self.rear_track),
        ):
            if bar > 0.0:
                diff = (g[left] - g[right]) / track
                matrix = matrix + bar * np.outer(diff, diff)
        tyres = (tyre_front, tyre_front, tyre_rear, tyre_rear)
        inputs = np.zeros((7, 4))
        for i, kt in enumerate(tyres):
            matrix[3 + i, 3 + i] += kt
            inputs[3 + i, i] = kt
        return matrix, inputs

    def _stiffness(self):
        return self._assemble(
            self.front_stiffness,
            self.rear_stiffness,
            self.front_tyre_stiffness,
            self.rear_tyre_stiffness,
            self.front_antiroll_stiffness,
            self.rear_antiroll_stiffness,
        )

    def _damping(self):
        return self._assemble(
            self.front_damping, self.rear_damping, self.front_tyre_damping, self.rear_tyre_damping
        )

    def stiffness_matrix(self) -> np.ndarray:
        return self._stiffness()[0]

    def damping_matrix(self) -> np.ndarray:
        return self._damping()[0]

    def modes(self) -> Modes:
        """Undamped natural frequencies (Hz) and mode shapes of the seven DOF."""
        return undamped_modes(self.mass_matrix(), self.stiffness_matrix(), COORDINATES)

    def body_frequencies(self) -> dict[str, float]:
        """Heave, pitch and roll frequencies (Hz): of the three modes with the largest share of
        sprung-body kinetic energy, each named after its dominant body coordinate
        (m z^2, Iyy theta^2, Ixx phi^2 of the mass-normalised shape)."""
        modes = self.modes()
        inertia = np.array([self.sprung_mass, self.pitch_inertia, self.roll_inertia])
        body_energy = inertia[:, None] * modes.shapes[:3] ** 2  # (3, 7), columns sum to <= 1
        chosen = np.argsort(-body_energy.sum(axis=0))[:3]
        result: dict[str, float] = {}
        for j in chosen:
            name = ("heave", "pitch", "roll")[int(np.argmax(body_energy[:, j]))]
            if name in result:
                raise ModelError(
                    f"FullCar.body_frequencies: two body modes are dominated by {name}; "
                    "the heave/pitch/roll naming does not apply to this car"
                )
            result[name] = float(modes.frequencies[j])
        return result

    def olley_check(self) -> list[OlleyRule]:
        """Olley's rules (Rehnberg2008, section 4.1) on heave, pitch and roll frequencies."""
        f = self.body_frequencies()
        return olley_check(f["heave"], f["pitch"], roll_frequency=f["roll"])

    def state_space(self) -> StateSpace:
        """x' = A x + B u with x = [q, q'], u = [w_fl, w_fr, w_rl, w_rr, then their rates], y = q."""
        k, k_in = self._stiffness()
        c, c_in = self._damping()
        return state_space(
            self.mass_matrix(), c, k, k_in, c_in, COORDINATES, tuple(f"w_{corner}" for corner in CORNERS)
        )

    def frequency_response(self, frequency) -> np.ndarray:
        """H (n_f, 7, 4): complex response of each coordinate to a unit height at each corner
        (order fl, fr, rl, rr).

        Parameters
        ----------
        frequency : float or array_like of float
            Frequencies, Hz, shape ``(n_f,)``.
        """
        k, k_in = self._stiffness()
        c, c_in = self._damping()
        return frequency_response_matrix(self.mass_matrix(), c, k, k_in, c_in, frequency)

    def road_cross_spectrum(self, frequency, speed: float, road_psd, coherence=1.0) -> np.ndarray:
        """4 x 4 cross-spectral matrix of the corner inputs (n_f, 4, 4), m^2/Hz.

        Parameters
        ----------
        frequency : array (n_f,)
            Temporal frequency (Hz).
        speed : float
            Forward speed (m/s), > 0; the rear wheels lag by L / speed.
        road_psd : array (n_f,) or float
            One-track displacement PSD in the time domain (m^2/Hz) at ``frequency``.
        coherence : array (n_f,) or float
            Real left/right cross-spectrum ratio in [0, 1].
        """
        check_positive("FullCar.road_cross_spectrum", speed=speed)
        f = np.atleast_1d(np.asarray(frequency, dtype=np.float64))
        psd = np.broadcast_to(np.asarray(road_psd, dtype=np.float64), f.shape)
        coh = np.broadcast_to(np.asarray(coherence, dtype=np.float64), f.shape)
        if np.any(psd < 0.0) or not np.all(np.isfinite(psd)):
            raise InputError("FullCar: road_psd must be finite and >= 0")
        if np.any((coh < 0.0) | (coh > 1.0)):
            raise InputError("FullCar: coherence must lie in [0, 1]")
        delay = np.array([0.0, 0.0, 1.0, 1.0]) * self.wheelbase / speed
        side = np.array([0, 1, 0, 1])
        same_side = side[:, None] == side[None, :]
        phase = np.exp(-2j * np.pi * f[:, None, None] * (delay[:, None] - delay[None, :])[None])
        weight = np.where(same_side[None], 1.0, coh[:, None, None])
        return psd[:, None, None] * weight * phase

    def response_psd(self, frequency, speed: float, road_psd, coherence=1.0) -> dict[str, np.ndarray]:
        """Auto-PSD of each coordinate (m^2/Hz or rad^2/Hz) for the random road of
        :meth:`road_cross_spectrum`: S_q = H S_w H^H (diagonal).

        Parameters
        ----------
        frequency : array_like of float
            Temporal frequencies, Hz, shape ``(n_f,)``.
        speed : float
            Forward speed, m/s (> 0); the rear wheels lag by L / speed.
        road_psd : float or array_like of float
            One-track road displacement PSD in the time domain, m^2/Hz, at ``frequency``.
        coherence : float or array_like of float
            Real left/right cross-spectrum ratio in [0, 1] (1: identical tracks).
        """
        h = self.frequency_response(frequency)
        s_in = self.road_cross_spectrum(frequency, speed, road_psd, coherence)
        s_q = np.einsum("fij,fjk,flk->fil", h, s_in, np.conj(h))
        diag = np.real(np.einsum("fii->fi", s_q))
        return {name: diag[:, i] for i, name in enumerate(COORDINATES)}
