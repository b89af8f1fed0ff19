"""The linear quarter car of [Kaka] (eq. 1-5).

Two masses in series: the body (sprung mass m_s, Ka'ka's m2, displacement y) on the spring k
(k2) and the damper c, over the wheel (unsprung mass m_u, m1, displacement x) on the tyre k_t
(k1, optionally with a tyre damper c_t), which follows the road u. [Kaka] eq. 1 and 2:

    m_u x'' + (c + c_t) x' + (k_t + k) x = c y' + k y + k_t u + c_t u'
    m_s y'' + c y' + k y = c x' + k x

(the paper has c_t = 0). All displacements are measured from the static equilibrium, z up
(ISO 8855), in m; forces in N.

State order ``(body_z, wheel_z, body_velocity, wheel_velocity)``. Outputs, in this order:

=====================  ======  ===========================================================
``body_z``             m       body displacement y
``wheel_z``            m       wheel displacement x
``body_velocity``      m/s     y'
``wheel_velocity``     m/s     x'
``suspension_travel``  m       y - x: positive when the suspension extends (rebound),
                               negative in compression (jounce)
``tyre_force``         N       dynamic tyre force k_t (u - x) + c_t (u' - x'): compression
                               positive, on top of the static wheel load (m_s + m_u) g; the
                               linear model lets the total go below zero (no lift-off; see
                               :class:`NonlinearQuarterCar`)
``body_acceleration``  m/s^2   y''
=====================  ======  ===========================================================
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from scipy.integrate import trapezoid

from roadload.errors import InputError
from roadload.signals import Signal
from roadload.tyre._load import load_coefficient
from roadload.vehicle.quarter_car import _inputs, _rig
from roadload.vehicle.quarter_car._discrete import causal_foh, run_four_states
from roadload.vehicle.quarter_car._modes import Mode, modes_from_eigenvalues, undamped_frequencies

GRAVITY = 9.80665  # standard acceleration of gravity, m/s^2 (ISO 80000-3)

STATES = ("body_z", "wheel_z", "body_velocity", "wheel_velocity")
OUTPUTS = ("body_z", "wheel_z", "body_velocity", "wheel_velocity", "suspension_travel", "tyre_force",
           "body_acceleration")
OUTPUT_UNITS = ("m", "m", "m/s", "m/s", "m", "N", "m/s^2")
RESPONSES = ("body", "wheel", "travel", "tyre_force", "body_acceleration")

# The IRI reference ("golden") quarter car per unit sprung mass: k_t/m_s = 653 s^-2,
# k/m_s = 63.3 s^-2, c/m_s = 6.0 s^-1, m_u/m_s = 0.15 (Sayers, Gillespie & Queiroz, World Bank
# Technical Paper 46, 1986; ASTM E1926).
_GOLDEN_CAR = {"tyre": 653.0, "spring": 63.3, "damping": 6.0, "mass_ratio": 0.15}


@dataclass(frozen=True)
class QuarterCar:
    """Linear 2-DOF quarter car (Kaka, eq. 1-5), parameters in SI units.

    Parameters
    ----------
    sprung_mass : float
        Body mass on this corner m_s ([Kaka]: m2), kg, > 0.
    unsprung_mass : float
        Wheel, hub and the moving part of the suspension m_u ([Kaka]: m1), kg, > 0.
    spring_stiffness : float
        Suspension spring rate at the wheel k ([Kaka]: k2), N/m, > 0.
    damping : float
        Suspension damper coefficient at the wheel c, N s/m, >= 0 (0 is the undamped textbook case).
    tyre_stiffness : float
        Vertical tyre stiffness k_t ([Kaka]: k1), N/m, > 0.
    tyre_damping : float
        Vertical tyre damping c_t, N s/m, >= 0 (default 0, as in [Kaka]).

    Examples
    --------
    A passenger-car corner: body bounce at 1.24 Hz, wheel hop at 10.8 Hz; at 0 Hz the body follows the road
    (Kaka, eq. 3 at s = 0); the static wheel load is (m_s + m_u) g in N.

    >>> from roadload.vehicle import QuarterCar
    >>> car = QuarterCar(sprung_mass=320.0, unsprung_mass=48.0, spring_stiffness=20256.0, damping=1920.0,
    ...                  tyre_stiffness=208960.0)
    >>> body, wheel_hop = car.eigen()
    >>> round(body.natural_frequency, 2), round(wheel_hop.natural_frequency, 2), round(body.damping_ratio, 2)
    (1.24, 10.76, 0.33)
    >>> complex(car.frequency_response([0.0])["body"][0])
    (1+0j)
    >>> round(car.static_wheel_load, 1)
    3608.8
    """

    sprung_mass: float
    unsprung_mass: float
    spring_stiffness: float
    damping: float
    tyre_stiffness: float
    tyre_damping: float = 0.0

    def __post_init__(self) -> None:
        units = {"sprung_mass": "kg", "unsprung_mass": "kg", "spring_stiffness": "N/m",
                 "damping": "N*s/m", "tyre_stiffness": "N/m", "tyre_damping": "N*s/m"}
        for name, unit in units.items():
            value = _inputs.check_number(name, getattr(self, name), unit=unit,
                                         allow_zero=name in ("damping", "tyre_damping"))
            object.__setattr__(self, name, value)

    # ------------------------------------------------------------------ parameter sets
    @classmethod
    def golden_car(cls, sprung_mass: float = 250.0) -> QuarterCar:
        """The IRI reference quarter car scaled to ``sprung_mass`` [kg].

        Per unit sprung mass k_t/m_s = 653 s^-2, k/m_s = 63.3 s^-2, c/m_s = 6.0 s^-1 and
        m_u/m_s = 0.15: Sayers, Gillespie & Queiroz, *The International Road Roughness Experiment*,
        World Bank Technical Paper 45/46 (1986), and ASTM E1926. Body mode about 1.2 Hz, wheel hop
        about 11 Hz.

        Parameters
        ----------
        sprung_mass : float
            Body mass m_s carried by the corner, kg (> 0).
        """
        ms = _inputs.check_number("sprung_mass", sprung_mass, unit="kg")
        return cls(sprung_mass=ms, unsprung_mass=_GOLDEN_CAR["mass_ratio"] * ms,
                   spring_stiffness=_GOLDEN_CAR["spring"] * ms, damping=_GOLDEN_CAR["damping"] * ms,
                   tyre_stiffness=_GOLDEN_CAR["tyre"] * ms)

    @classmethod
    def passenger_car(cls) -> QuarterCar:
        """A typical passenger-car corner: the IRI golden car (see :meth:`golden_car`) at m_s = 320 kg.

        m_s = 320 kg, m_u = 48 kg, k = 20.3 kN/m, c = 1.92 kN s/m, k_t = 209 kN/m: inside the
        ranges Gillespie (*Fundamentals of Vehicle Dynamics*, 1992, ch. 5: ride frequency 1-1.5 Hz,
        wheel hop 10-12 Hz, m_u/m_s about 0.1-0.15) gives for passenger cars.
        """
        return cls.golden_car(320.0)

    @classmethod
    def rig_example(cls) -> QuarterCar:
        """The quarter car of the pneumatic-cylinder test rig of [Kaka]: m1 = 150 kg wheel, m2 = 416 kg
        body (sec. 3), k1 = 40576.1 N/m tyre, k2 = 32167 N/m spring (sec. 2.2), c = 1000 N s/m.

        The damping is the 1000 N s/m of eq. 16; sec. 2.2 prints "c = 4153 Ns/mm" (4.2e6 N s/m),
        which would lock the suspension. The paper's step-response figures (sec. 4) do not follow
        from these values with eq. 1-5 (body overshoot 0.195 m at 0.49 s for a 0.1 m step, not
        0.156 m at 0.61 s); roadload is checked against the equations, not those figures.
        """
        return cls(sprung_mass=416.0, unsprung_mass=150.0, spring_stiffness=32167.0, damping=1000.0,
                   tyre_stiffness=40576.1)

    @classmethod
    def seed_001(cls) -> QuarterCar:
        """Deprecated name of :meth:`rig_example` (the same car); warns with ``DeprecationWarning``.

        Returns
        -------
        QuarterCar
            ``QuarterCar.rig_example()``.
        """
        warnings.warn("QuarterCar.seed_001() is deprecated; use QuarterCar.rig_example() (the same car)",
                      DeprecationWarning, stacklevel=2)
        return cls.rig_example()

    @property
    def static_wheel_load(self) -> float:
        """Static tyre load (m_s + m_u) g, N (Kaka, eq. 17: F_Dv)."""
        return (self.sprung_mass + self.unsprung_mass) * GRAVITY

    # ------------------------------------------------------------------ linear-system forms
    @property
    def input_names(self) -> tuple[str, ...]:
        """Inputs of :meth:`state_space`: ``road_z`` [m], plus ``road_z_dot`` [m/s] when c_t > 0."""
        return ("road_z", "road_z_dot") if self.tyre_damping > 0 else ("road_z",)

    def _continuous(self):
        ms, mu, k, c = self.sprung_mass, self.unsprung_mass, self.spring_stiffness, self.damping
        kt, ct = self.tyre_stiffness, self.tyre_damping
        a = np.array([
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-k / ms, k / ms, -c / ms, c / ms],
            [k / mu, -(k + kt) / mu, c / mu, -(c + ct) / mu],
        ])
        b_road = np.array([0.0, 0.0, 0.0, kt / mu])
        b_rate = np.array([0.0, 0.0, 0.0, ct / mu])
        c_out = np.zeros((len(OUTPUTS), 4))
        c_out[:4] = np.eye(4)
        c_out[4] = [1.0, -1.0, 0.0, 0.0]
        c_out[5] = [0.0, -kt, 0.0, -ct]
        c_out[6] = a[2]
        d_road = np.array([0, 0, 0, 0, 0, kt, 0], dtype=float)
        d_rate = np.array([0, 0, 0, 0, 0, ct, 0], dtype=float)
        return a, b_road, b_rate, c_out, d_road, d_rate

    def state_space(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Continuous state-space matrices (A, B, C, D) of [Kaka] eq. 1-2.

        States :data:`STATES`, outputs :data:`OUTPUTS` (see the module docstring for signs and
        units), inputs :attr:`input_names`: the road displacement, and with a tyre damper also the
        road velocity (its column of B is c_t/m_u on the wheel acceleration, of D c_t on the tyre
        force). A is (4, 4), B (4, 1) or (4, 2), C (7, 4), D (7, 1) or (7, 2).
        """
        a, b_road, b_rate, c_out, d_road, d_rate = self._continuous()
        if self.tyre_damping > 0:
            return a, np.column_stack([b_road, b_rate]), c_out, np.column_stack([d_road, d_rate])
        return a, b_road[:, None], c_out, d_road[:, None]

    def frequency_response(self, frequency) -> dict[str, np.ndarray]:
        """Complex responses to a unit road displacement at ``frequency`` [Hz], closed form.

        ``'body'`` is [Kaka] eq. 3, Y/U = k1 (c s + k2) / [m1 m2 s^4 + (m1 + m2) c s^3 +
        (k1 m2 + (m1 + m2) k2) s^2 + k1 c s + k1 k2]; ``'wheel'`` is eq. 5, X/U = k1 (m2 s^2 + c s
        + k2) / {(m1 s^2 + c s + k1 + k2)(m2 s^2 + c s + k2) - (c s + k2)^2}; s = 2 pi i f. With a
        tyre damper k1 becomes k1 + c_t s in the numerators and c_t enters the denominators as the
        product written out below (they reduce to eq. 3 and 5 for c_t = 0). From them
        ``'travel'`` = Y/U - X/U [m/m], ``'tyre_force'`` = (k1 + c_t s)(1 - X/U) [N/m] and
        ``'body_acceleration'`` = s^2 Y/U [(m/s^2)/m].

        Parameters
        ----------
        frequency : float or array_like of float
            Frequencies, Hz (>= 0, at least one).
        """
        f = np.asarray(frequency, dtype=float)
        if f.size == 0 or not np.all(np.isfinite(f)) or np.any(f < 0):
            raise InputError("frequency must be finite values >= 0 Hz (at least one)")
        s = 2j * np.pi * f
        m1, m2, k1, k2 = self.unsprung_mass, self.sprung_mass, self.tyre_stiffness, self.spring_stiffness
        c, ct = self.damping, self.tyre_damping
        tyre = k1 + ct * s
        den3 = (m1 * m2 * s**4 + ((m1 + m2) * c + m2 * ct) * s**3
                + (k1 * m2 + (m1 + m2) * k2 + c * ct) * s**2 + (k1 * c + ct * k2) * s + k1 * k2)
        body = tyre * (c * s + k2) / den3
        den5 = (m1 * s**2 + (c + ct) * s + k1 + k2) * (m2 * s**2 + c * s + k2) - (c * s + k2) ** 2
        wheel = tyre * (m2 * s**2 + c * s + k2) / den5
        return {"body": body, "wheel": wheel, "travel": body - wheel,
                "tyre_force": tyre * (1.0 - wheel), "body_acceleration": s**2 * body}

    def body_force_response(self, frequency) -> dict[str, np.ndarray]:
        """Responses to a unit downward force on the body ([Kaka]'s rig, eq. 14-15); see
        :func:`roadload.vehicle.quarter_car.body_force_response`.

        Parameters
        ----------
        frequency : float or array_like of float
            Frequencies, Hz (>= 0, at least one).
        """
        return _rig.body_force_response(self, frequency)

    def eigen(self) -> tuple[Mode, Mode]:
        """The body and wheel-hop modes from the eigenvalues of A, sorted by natural frequency.

        Each :class:`roadload.vehicle.quarter_car.Mode` carries the undamped frequency (closed
        form, :func:`undamped_frequencies`), the natural and damped frequencies [Hz] and the
        damping ratio of the damped system.
        """
        lam = np.linalg.eigvals(self._continuous()[0])
        undamped = undamped_frequencies(self.sprung_mass, self.unsprung_mass, self.spring_stiffness,
                                        self.tyre_stiffness)
        return modes_from_eigenvalues(lam, undamped)

    # ------------------------------------------------------------------ time domain
    def discrete_state_space(self, rate: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Exact causal discretisation (Ad, Bd, Cd, Dd) at ``rate`` [Hz] for a piecewise-linear road.

        Inputs are ``(road_z, road_z_dot)``; the road velocity only feeds the tyre-damper term of
        ``tyre_force`` (column of Bd is zero), the motion follows the straight lines between road
        samples. The discrete state is xi = x - (B_rate + Gamma1) road_z (Gamma1 the hold matrix of
        the input B_q of ``_discretised``), not the physical state; from static equilibrium on
        a road that starts at 0 it starts at 0.

        Parameters
        ----------
        rate : float
            Sample rate, Hz (> 0).
        """
        rate = _inputs.check_number("rate", rate, unit="Hz")
        ad, bd, cd, dd, _ = _discretised(self, 1.0 / rate)
        return ad.copy(), bd.copy(), cd.copy(), dd.copy()

    def simulate(self, road: Signal, initial_state=None) -> Signal:
        """Response to a road displacement history, exact at the samples for a piecewise-linear road.

        Parameters
        ----------
        road : Signal
            Channel ``road_z`` (road height under the tyre, any length unit) and optionally
            ``road_z_dot`` (its rate, used in the tyre-damper term of the tyre force; default
            central differences of ``road_z``).
        initial_state : array_like of 4, optional
            Physical state (STATES order, m and m/s) at the first sample. Default: static
            equilibrium on the first road sample (body and wheel at road_z[0], at rest).

        Returns
        -------
        Signal
            Channels :data:`OUTPUTS` in :data:`OUTPUT_UNITS`, same rate and t0 as ``road``.
        """
        z, zd, dt = _inputs.road_arrays(road, need_rate=self.tyre_damping > 0)
        x0 = self._initial_state(initial_state, z[0])
        ad, bd, cd, dd, start = _discretised(self, dt)
        xi0 = x0 - start * z[0]
        u = np.column_stack([z, zd]) if self.tyre_damping > 0 else z[:, None]
        y = np.empty((z.size, len(OUTPUTS)))
        run_four_states(ad, bd, cd, dd, u, xi0, y)
        return Signal(y, road.rate, OUTPUTS, OUTPUT_UNITS, road.t0)

    def _initial_state(self, initial_state, z0: float) -> np.ndarray:
        if initial_state is None:
            return np.array([z0, z0, 0.0, 0.0])
        x0 = np.asarray(initial_state, dtype=float).reshape(-1)
        if x0.shape != (4,) or not np.all(np.isfinite(x0)):
            raise InputError(f"initial_state must be 4 finite numbers {STATES} (m, m/s); "
                             f"got {initial_state!r}")
        return x0

    def step_response(self, height: float, duration: float, rate: float) -> Signal:
        """Response to a road step of ``height`` [m] at t = 0, from rest at 0, for ``duration`` [s].

        The step is exact (the road is constant after t = 0, so the hold adds nothing). A tyre
        damper passes the velocity impulse c_t * height into the wheel: it starts with velocity
        c_t height / m_u. The returned Signal has the outputs and the ``road_z`` channel.

        Parameters
        ----------
        height : float
            Height of the road step, m.
        duration : float
            Length of the response, s.
        rate : float
            Sample rate, Hz.
        """
        road = _inputs.step_road(height, duration, rate)
        x0 = np.array([0.0, 0.0, 0.0, self.tyre_damping * float(height) / self.unsprung_mass])
        return self.simulate(road, initial_state=x0).merge(road.select(["road_z"]))

    def obstacle_response(self, speed: float, rate: float, *, height: float | None = None,
                          length: float | None = None, profile=None, duration: float | None = None,
                          lead_in: float = 0.0) -> Signal:
        """Response to crossing a half-sine bump (``height``, ``length`` in m) or a ``profile(x)``.

        The wheel meets the obstacle at ``speed`` [m/s] after ``lead_in`` [m]; ``duration``
        defaults to the crossing plus 2 s. Returns the outputs and the ``road_z`` channel.

        Parameters
        ----------
        speed : float
            Constant forward speed, m/s (> 0).
        rate : float
            Sample rate, Hz.
        height : float, optional
            Height of the half-sine bump, m (with ``length``).
        length : float, optional
            Length of the bump along the road, m (with ``height``).
        profile : callable, optional
            ``z = profile(x)``: road height (m) at distance x (m) from the start of the obstacle, in place of
            the bump.
        duration : float, optional
            Length of the response, s; default the crossing plus 2 s.
        lead_in : float
            Distance driven before the obstacle, m (>= 0).
        """
        road = _inputs.obstacle_road(speed, rate, height=height, length=length, profile=profile,
                                     duration=duration, lead_in=lead_in)
        return self.simulate(road).merge(road.select(["road_z"]))

    # ------------------------------------------------------------------ road load
    def dynamic_load_coefficient(self, tyre_force) -> float:
        """DLC = std(dynamic tyre force) / static wheel load (Cole & Cebon; [Kaka]'s F_Dv).

        ``tyre_force`` is a Signal with a ``tyre_force`` channel [N] (e.g. from :meth:`simulate`)
        or an array of tyre force [N]; the static load is :attr:`static_wheel_load`.

        Parameters
        ----------
        tyre_force : Signal or array_like of float
            A Signal with a ``tyre_force`` channel (N), or the tyre-force history, N.
        """
        force = tyre_force["tyre_force"] if isinstance(tyre_force, Signal) else tyre_force
        return load_coefficient(force, self.static_wheel_load)

    def dynamic_load_coefficient_from_psd(self, frequency, road_psd, speed: float | None = None) -> float:
        """DLC from a one-sided road displacement PSD, sigma_F^2 = int ``|H_F(f)|^2`` G(f) df.

        Without ``speed``: ``frequency`` in Hz and ``road_psd`` in m^2/Hz (temporal). With
        ``speed`` [m/s]: ``frequency`` is the spatial frequency n [cycles/m] and ``road_psd`` is
        G_d(n) in m^3 (ISO 8608), converted by f = n v, G(f) = G_d(n) / v. The integral is the
        trapezoid rule over the grid given, so the grid must cover the band where
        ``|H_F|^2 G`` carries the variance (for an ISO 8608 road, a few tenths of a Hz to ~100 Hz).

        Parameters
        ----------
        frequency : array_like of float
            Frequencies, Hz, or spatial frequencies n, cycles/m, with ``speed``; increasing, shape ``(m,)``.
        road_psd : array_like of float
            One-sided road displacement PSD at ``frequency``: m^2/Hz, or G_d(n) in m^3 with ``speed``;
            >= 0, shape ``(m,)``.
        speed : float, optional
            Driving speed, m/s, when the PSD is spatial.
        """
        n = np.asarray(frequency, dtype=float).reshape(-1)
        psd = np.asarray(road_psd, dtype=float).reshape(-1)
        if n.shape != psd.shape or n.size < 2:
            raise InputError("frequency and road_psd must be 1-D of one length >= 2; "
                             f"got {n.shape}, {psd.shape}")
        finite = np.all(np.isfinite(n)) and np.all(np.isfinite(psd))
        if not finite or np.any(psd < 0) or np.any(np.diff(n) <= 0):
            raise InputError("frequency must be finite and increasing, road_psd finite and >= 0")
        scale = 1.0
        if speed is not None:
            scale = _inputs.check_number("speed", speed, unit="m/s")
        gain = np.abs(self.frequency_response(n * scale)["tyre_force"]) ** 2
        # with speed: G(f) df = G_d(n)/v * v dn, so the integral over n needs no further factor
        variance = float(trapezoid(gain * psd, n))
        return math.sqrt(variance) / self.static_wheel_load


@lru_cache(maxsize=64)
def _discretised(car: QuarterCar, dt: float):
    """Discrete matrices of ``car`` at step ``dt`` (one matrix exponential per car and rate).

    The tyre-damper input is removed from the dynamics by the state q = x - B_rate u, for which
    q' = A q + (A B_rate + B_road) u: the road velocity then only appears in the outputs, and the
    first-order hold on u alone is exact for a piecewise-linear road. ``start`` maps the road
    height at t0 to the offset between the physical and the discrete initial state.
    """
    a, b_road, b_rate, c_out, d_road, d_rate = car._continuous()
    b_q = a @ b_rate + b_road
    d_q = c_out @ b_rate + d_road
    ad, bd, cd, dd, gamma1 = causal_foh(a, b_q[:, None], c_out, d_q[:, None], dt)
    bd = np.column_stack([bd, np.zeros(4)])
    dd = np.column_stack([dd, d_rate])
    start = b_rate + gamma1[:, 0]
    return ad, bd, cd, dd, start
