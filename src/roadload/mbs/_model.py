"""Model construction: bodies, joints, drivers and force elements, compiled into flat tables.

Coordinates
-----------
Each body carries ``q_b = [r_b, p_b]``: the global position of its centre of mass (the body
origin) and its Euler parameters (Haug ch. 6), so the configuration space has no singular
orientation. The normalisation ``p^T p = 1`` is *not* a constraint row: every update rotates
``p`` by a global rotation increment and re-normalises (:func:`roadload.mbs._rotation.rotate_quaternions`).
Variations, velocities and reactions use 6 coordinates per body, ``(delta r, delta pi)`` with
``delta pi`` a global virtual rotation. Why: the Jacobian's columns are then physical, so
``Phi_q^T lambda`` (SuspensionLoadsMethod, eq. 5) *is* a force and a moment about the centre of mass, the rank
count of the Jacobian is directly ``6 nb - dof`` (Gruebler, [Rehnberg2008] eq. 9) with no
normalisation rows to discount, and the Newton-Euler equations of the dynamics issue keep their
textbook form ``m r'' = F``, ``J omega' + omega x J omega = n`` with the same Jacobian.

At the design position every body frame is parallel to the global axes (``p = [1, 0, 0, 0]``),
so body-frame vectors are design-position global vectors relative to the centre of mass.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from roadload.errors import ModelError
from roadload.mbs._bushing import Bushing, flatten_bushings
from roadload.mbs._forces import ELEMENT_KINDS, ForceElement, PointLoad
from roadload.mbs._joints import Driver, Joint
from roadload.mbs._kernels import ROWS, body_frames

GROUND = "ground"


@dataclass(frozen=True)
class Body:
    """A rigid body: mass (kg), centre of mass (m, global at the design position), inertia
    tensor (kg m^2, about the centre of mass, global axes at the design position).

    Parameters
    ----------
    name : str
        Name of the body (unique in the model; ``'ground'`` is reserved).
    mass : float
        Mass, kg (>= 0).
    center_of_mass : numpy.ndarray
        Centre of mass, m, global at the design position, shape ``(3,)``.
    inertia : numpy.ndarray
        Inertia tensor about the centre of mass, kg m^2, global axes at the design position, shape
        ``(3, 3)``, symmetric.
    """

    name: str
    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))


@dataclass
class State:
    """Configuration: body origins ``r`` (nb, 3) m and Euler parameters ``p`` (nb, 4).

    Parameters
    ----------
    r : numpy.ndarray
        Body origins (centres of mass), m, global, shape ``(nb, 3)``.
    p : numpy.ndarray
        Euler parameters (unit quaternions) of the body orientations, shape ``(nb, 4)``.
    """

    r: np.ndarray
    p: np.ndarray

    def copy(self) -> State:
        return State(self.r.copy(), self.p.copy())


class Model:
    """A multibody model under construction.

    Parameters
    ----------
    name : str
        Name of the model (in messages and reports).
    gravity : array_like of float
        Gravitational acceleration, m/s^2, global, shape ``(3,)``; default 9.81 m/s^2 down (-z).

    Examples
    --------
    >>> m = Model("pendulum")
    >>> _ = m.add_body("arm", mass=1.0, center_of_mass=(0.5, 0, 0))
    >>> _ = m.add_joint("pivot", "revolute", "ground", "arm", point=(0, 0, 0), axis=(0, 1, 0))
    """

    def __init__(self, name: str = "model", gravity=(0.0, 0.0, -9.81)) -> None:
        self.name = name
        self.gravity = np.asarray(gravity, dtype=float)
        self.bodies: dict[str, Body] = {}
        self.joints: list[Joint] = []
        self.drivers: list[Driver] = []
        self.elements: list[ForceElement] = []
        self.bushings: list[Bushing] = []
        self._compiled: CompiledModel | None = None

    def add_body(self, name: str, mass: float, center_of_mass, inertia=None) -> Body:
        """Add a rigid body; its origin is its centre of mass.

        Parameters
        ----------
        name : str
            Name of the body (unique; ``'ground'`` is reserved).
        mass : float
            Mass, kg (>= 0).
        center_of_mass : array_like of float
            Centre of mass, m, global at the design position, shape ``(3,)``.
        inertia : array_like of float, optional
            Inertia tensor about the centre of mass, kg m^2, global axes at the design position: shape
            ``(3, 3)`` symmetric, or ``(3,)`` for the diagonal; default zero.
        """
        if name == GROUND or name in self.bodies:
            raise ModelError(f"model '{self.name}': body name '{name}' is used twice or reserved")
        com = np.asarray(center_of_mass, dtype=float).reshape(3)
        inertia = np.zeros((3, 3)) if inertia is None else np.asarray(inertia, dtype=float)
        if inertia.shape == (3,):
            inertia = np.diag(inertia)
        if not (np.isfinite(mass) and mass >= 0) or not np.all(np.isfinite(com)):
            raise ModelError(f"body '{name}': mass must be >= 0 and the centre of mass finite")
        if inertia.shape != (3, 3) or not np.allclose(inertia, inertia.T):
            raise ModelError(f"body '{name}': inertia must be a symmetric 3x3 tensor (kg m^2)")
        body = Body(name, float(mass), com, inertia)
        self.bodies[name] = body
        self._compiled = None
        return body

    def add_joint(self, name: str, kind: str, parent: str, child: str, point, **options) -> Joint:
        """Add a joint (see :class:`roadload.mbs.Joint` for the kinds and options).

        Parameters
        ----------
        name : str
            Name of the joint (unique in the model).
        kind : str
            One of ``spherical universal revolute cylindrical translational inline fixed distance``.
        parent : str
            Parent body (``'ground'`` for the ground).
        child : str
            Child body; reactions are reported on it from the parent.
        point : array_like of float
            Joint point, m, global at the design position, shape ``(3,)``.
        **options
            ``axis``, ``axis_child``, ``point_child``, ``length`` as the kind needs them (:class:`Joint`).
        """
        self._check_names(name, parent, child)
        joint = Joint(name, kind, parent, child, np.asarray(point, dtype=float), **options)
        self.joints.append(joint)
        self._compiled = None
        return joint

    def add_driver(self, name: str, parent: str, child: str, point, direction, kind: str = "point",
                   function=None, velocity=None, acceleration=None) -> Driver:
        """Add a driver (see :class:`roadload.mbs.Driver`).

        Parameters
        ----------
        name : str
            Name of the driver (unique in the model).
        parent : str
            The body the direction is fixed to (normally ``'ground'``).
        child : str
            The body whose point or rotation is prescribed.
        point : array_like of float
            The driven point, m, global at the design position, shape ``(3,)``.
        direction : array_like of float
            Direction of the coordinate or the rotation axis, fixed on the parent, shape ``(3,)``.
        kind : {'point', 'angle'}
            A displacement along ``direction`` (m) or a rotation about it (rad).
        function : callable, optional
            ``s(t)``, m or rad at time t (s); None for a driver whose value is passed to the solver.
        velocity : callable, optional
            ``s'(t)``, m/s or rad/s; default central differences of ``function``.
        acceleration : callable, optional
            ``s''(t)``, m/s^2 or rad/s^2; default central differences of ``function``.
        """
        self._check_names(name, parent, child)
        driver = Driver(name, parent, child, np.asarray(point, dtype=float), np.asarray(direction, float),
                        kind, function, velocity, acceleration)
        self.drivers.append(driver)
        self._compiled = None
        return driver

    def add_element(self, name: str, kind: str, body_a: str, point_a, body_b: str, point_b, *,
                    stiffness: float = 0.0, free_length: float | None = None, preload: float = 0.0,
                    damping: float = 0.0) -> ForceElement:
        """Add a spring, bump stop or damper between two points (compression-positive force).

        For a spring, give ``free_length`` or ``preload`` (force at the design length, N); for a
        bump stop ``free_length`` is the length at first contact.

        Parameters
        ----------
        name : str
            Name of the element (unique in the model).
        kind : {'spring', 'bump_stop', 'damper'}
            The element.
        body_a : str
            Body of the first end.
        point_a : array_like of float
            First end, m, global at the design position, shape ``(3,)``.
        body_b : str
            Body of the second end.
        point_b : array_like of float
            Second end, m, global at the design position, shape ``(3,)``.
        stiffness : float
            Spring or bump-stop rate, N/m.
        free_length : float, optional
            Free length of a spring, or length at first contact of a bump stop, m; default from
            ``preload`` (spring) or the design length.
        preload : float
            Spring force at the design length, N (compression positive), used when ``free_length`` is not given.
        damping : float
            Damper coefficient, N s/m.
        """
        self._check_names(name, body_a, body_b)
        if kind not in ELEMENT_KINDS:
            raise ModelError(f"element '{name}': kind '{kind}' unknown; accepted: {', '.join(ELEMENT_KINDS)}")
        pa, pb = np.asarray(point_a, float).reshape(3), np.asarray(point_b, float).reshape(3)
        design = float(np.linalg.norm(pb - pa))
        if design < 1e-9:
            raise ModelError(f"element '{name}': its two points coincide")
        if free_length is None:
            if kind == "spring" and preload and not stiffness > 0:
                raise ModelError(f"spring '{name}': a preload needs a stiffness > 0")
            free_length = design + (preload / stiffness if stiffness > 0 else 0.0)
        element = ForceElement(name, kind, body_a, pa, body_b, pb, float(stiffness), float(free_length),
                               float(damping))
        self.elements.append(element)
        self._compiled = None
        return element

    def add_bushing(self, name: str, body_a: str, body_b: str, point, stiffness, damping=None, *,
                    axis=None, frame=None, curves: dict | None = None) -> Bushing:
        """Add a six-component bushing (:class:`Bushing`) between ``body_a`` (chassis
        side, carries the frame) and ``body_b`` at ``point`` (global, design position).

        Parameters
        ----------
        stiffness : (6,) diagonal or (6, 6) in the bushing frame, translations f g h (N/m) then
            rotations about them (N m/rad).
        damping : (6,) or (6, 6), N s/m and N m s/rad; default none.
        axis : the frame's h axis (e.g. an arm's pivot axis), f and g across it.
        frame : instead of ``axis``: ``'global'`` (global axes at the design position) or a 3x3
            rotation matrix with columns f, g, h.
        curves : optional ``{direction: (deflection, force)}``, direction in x y z rx ry rz: a
            non-linear restoring force added to the linear part.
        name : str
            Name of the bushing (unique in the model).
        body_a : str
            The chassis-side body; it carries the bushing frame.
        body_b : str
            The other body.
        point : array_like of float
            Bushing centre, m, global at the design position, shape ``(3,)``.
        """
        self._check_names(name, body_a, body_b)
        bushing = Bushing(name, body_a, body_b, point, stiffness, np.zeros(6) if damping is None else damping,
                          axis=axis, curves=curves or {}, frame=frame)
        self.bushings.append(bushing)
        self._compiled = None
        return bushing

    def _check_names(self, name: str, *bodies: str) -> None:
        used = ({j.name for j in self.joints} | {d.name for d in self.drivers}
                | {e.name for e in self.elements} | {b.name for b in self.bushings})
        if name in used:
            raise ModelError(f"model '{self.name}': element name '{name}' is used twice")
        for body in bodies:
            if body != GROUND and body not in self.bodies:
                raise ModelError(f"'{name}' refers to body '{body}', which the model does not have; "
                                 f"bodies: {', '.join([GROUND, *self.bodies])}")

    def compile(self) -> CompiledModel:
        """The flat tables of this model (cached until the model changes)."""
        if self._compiled is None:
            self._compiled = CompiledModel.build(self)
        return self._compiled


@dataclass(frozen=True)
class CompiledModel:
    """Flat arrays of a model: what the compiled kernels and the solvers work on.

    ``rows[k] = (element name, equation name)`` names each constraint row; joint rows come first,
    then one row per driver (in the order the drivers were added).

    Attributes
    ----------
    name : str
        Name of the model.
    body_names : tuple of str
        Body names; body ``b`` of every table is ``body_names[b]`` (-1 is the ground).
    masses : numpy.ndarray
        Body masses, kg, shape ``(nb,)``.
    inertias : numpy.ndarray
        Inertia tensors about each centre of mass in body axes, kg m^2, shape ``(nb, 3, 3)``.
    r0 : numpy.ndarray
        Body origins (centres of mass) at the design position, m, shape ``(nb, 3)``.
    p0 : numpy.ndarray
        Euler parameters at the design position (identity), shape ``(nb, 4)``.
    pint : numpy.ndarray
        Constraint primitives, int, shape ``(n_prim, 5)``: ``[kind, body_i, body_j, row, driver]``.
    pflt : numpy.ndarray
        Their body-frame vectors and constant, shape ``(n_prim, 16)``:
        ``[a_i(3), a_j(3), u_i(3), v_j(3), w_i(3), c]`` (m).
    m : int
        Number of constraint rows (joints and drivers).
    n_joint_rows : int
        Number of joint rows (they come first).
    rows : tuple of (str, str)
        ``(element name, equation name)`` of each constraint row.
    joint_rows : dict of str to slice
        Joint name -> its rows.
    driver_rows : dict of str to int
        Driver name -> its row.
    joints : tuple of Joint
        The joints, in the order added.
    drivers : tuple of Driver
        The drivers, in the order added.
    fint : numpy.ndarray
        Two-point force elements, int, shape ``(n_el, 3)``: ``[kind, body_a, body_b]``.
    fflt : numpy.ndarray
        Their body-frame points and constants, shape ``(n_el, 10)``:
        ``[pa(3), pb(3), k, L0, c, unused]`` (m, N/m, m, N s/m).
    elements : tuple of ForceElement
        The force elements, in the order added.
    gravity : numpy.ndarray
        Gravitational acceleration, m/s^2, global, shape ``(3,)``.
    bint : numpy.ndarray
        Bushings, int, shape ``(n_bushing, 14)``: ``[a, b, start_0..5, n_0..5]`` of the curve tables.
    bflt : numpy.ndarray
        Bushing points, frame and matrices, shape ``(n_bushing, 87)``:
        ``[pa(3), pb(3), F(9), K(36), C(36)]``.
    bcurves : numpy.ndarray
        The bushings' curve tables, x values then y values, concatenated.
    bushings : tuple of Bushing
        The bushings, in the order added.
    """

    name: str
    body_names: tuple[str, ...]
    masses: np.ndarray
    inertias: np.ndarray
    r0: np.ndarray
    p0: np.ndarray
    pint: np.ndarray
    pflt: np.ndarray
    m: int
    n_joint_rows: int
    rows: tuple[tuple[str, str], ...]
    joint_rows: dict
    driver_rows: dict
    joints: tuple[Joint, ...]
    drivers: tuple[Driver, ...]
    fint: np.ndarray
    fflt: np.ndarray
    elements: tuple[ForceElement, ...]
    gravity: np.ndarray
    bint: np.ndarray = field(default_factory=lambda: np.zeros((0, 14), dtype=np.int64))
    bflt: np.ndarray = field(default_factory=lambda: np.zeros((0, 87)))
    bcurves: np.ndarray = field(default_factory=lambda: np.zeros(1))
    bushings: tuple = ()

    @property
    def nb(self) -> int:
        return len(self.body_names)

    def index(self, body: str) -> int:
        """Body index (-1 for the ground).

        Parameters
        ----------
        body : str
            A body name (``'ground'`` gives -1).
        """
        if body == GROUND:
            return -1
        try:
            return self.body_names.index(body)
        except ValueError:
            raise ModelError(f"model '{self.name}' has no body '{body}'; bodies: "
                             f"{', '.join(self.body_names)}") from None

    @cached_property
    def _design_dof(self):
        """The mobility report at the design position (:func:`roadload.mbs.degrees_of_freedom`), taken once:
        a compiled model's tables do not change (a changed model compiles to a new one), and a run's start
        checks it again for every run (a Gram-Schmidt over the Jacobian's rows in Python, 5 ms on a car)."""
        from roadload.mbs._kinematics import _dof_report  # that module imports this one

        return _dof_report(self, self.initial_state())

    def initial_state(self) -> State:
        return State(self.r0.copy(), self.p0.copy())

    def local(self, body: str, point) -> np.ndarray:
        """Body-frame vector of a global design-position point on ``body``.

        Parameters
        ----------
        body : str
            A body name.
        point : array_like of float
            A point, m, global at the design position, shape ``(3,)``.
        """
        b = self.index(body)
        return np.asarray(point, float) - (self.r0[b] if b >= 0 else 0.0)

    def point(self, state: State, body: str, local) -> np.ndarray:
        """Current global position of a body-frame point.

        Parameters
        ----------
        state : State
            The configuration.
        body : str
            A body name (``'ground'``: the point is global).
        local : array_like of float
            The point in the body frame, m, shape ``(3,)`` (from :meth:`CompiledModel.local`).
        """
        b = self.index(body)
        if b < 0:
            return np.asarray(local, float).copy()
        return state.r[b] + body_frames(state.p[b:b + 1])[0] @ np.asarray(local, float)

    def rotation(self, state: State, body: str) -> np.ndarray:
        """Rotation matrix (body to global axes) of ``body`` in ``state``; the identity for the ground.

        Parameters
        ----------
        state : State
            The configuration.
        body : str
            A body name.
        """
        b = self.index(body)
        return np.eye(3) if b < 0 else body_frames(state.p[b:b + 1])[0]

    @classmethod
    def build(cls, model: Model) -> CompiledModel:
        """The flat tables of ``model`` (what :meth:`Model.compile` returns).

        Parameters
        ----------
        model : Model
            The model to compile (at least one body).
        """
        names = tuple(model.bodies)
        if not names:
            raise ModelError(f"model '{model.name}' has no bodies")
        r0 = np.array([model.bodies[n].center_of_mass for n in names], dtype=float)
        index = {n: k for k, n in enumerate(names)}
        index[GROUND] = -1

        def mapper(body):
            origin = r0[index[body]] if index[body] >= 0 else np.zeros(3)

            def to_body(point=None, direction=None):
                if point is not None:
                    return np.asarray(point, float) - origin
                return np.asarray(direction, float)
            return to_body

        pint, pflt, rows, joint_rows, driver_rows = [], [], [], {}, {}
        row = 0
        for joint in model.joints:
            start = row
            for kind, flt in joint.primitives(mapper(joint.parent), mapper(joint.child)):
                pint.append([kind, index[joint.parent], index[joint.child], row, -1])
                pflt.append(flt)
                row += ROWS[kind]
            rows.extend((joint.name, eq) for eq in joint.equations)
            joint_rows[joint.name] = slice(start, row)
        n_joint_rows = row
        for k, driver in enumerate(model.drivers):
            kind, flt = driver.primitive(mapper(driver.parent), mapper(driver.child), k)
            pint.append([kind, index[driver.parent], index[driver.child], row, k])
            pflt.append(flt)
            rows.append((driver.name, driver.kind))
            driver_rows[driver.name] = row
            row += 1
        fint, fflt = [], []
        for element in model.elements:
            flt = np.zeros(10)
            flt[0:3] = mapper(element.body_a)(point=element.point_a)
            flt[3:6] = mapper(element.body_b)(point=element.point_b)
            flt[6], flt[7], flt[8] = element.stiffness, element.free_length, element.damping
            fint.append([ELEMENT_KINDS[element.kind], index[element.body_a], index[element.body_b]])
            fflt.append(flt)
        bint, bflt, bcurves = flatten_bushings(model.bushings, lambda body, point: mapper(body)(point=point),
                                               index)
        nb = len(names)
        return cls(
            name=model.name, body_names=names,
            masses=np.array([model.bodies[n].mass for n in names]),
            inertias=np.array([model.bodies[n].inertia for n in names]),
            r0=r0, p0=np.tile([1.0, 0.0, 0.0, 0.0], (nb, 1)),
            pint=np.array(pint, dtype=np.int64).reshape(-1, 5), pflt=np.array(pflt, float).reshape(-1, 16),
            m=row, n_joint_rows=n_joint_rows, rows=tuple(rows), joint_rows=joint_rows,
            driver_rows=driver_rows, joints=tuple(model.joints), drivers=tuple(model.drivers),
            fint=np.array(fint, dtype=np.int64).reshape(-1, 3), fflt=np.array(fflt, float).reshape(-1, 10),
            elements=tuple(model.elements), gravity=model.gravity.copy(),
            bint=bint, bflt=bflt, bcurves=bcurves, bushings=tuple(model.bushings),
        )

    def with_bushings(self, bushings) -> CompiledModel:
        """This model with more bushings (:class:`roadload.mbs.Bushing`): the tables are
        rebuilt from all of them, so every solver sees one set.

        Parameters
        ----------
        bushings : iterable of Bushing
            The bushings to add.
        """
        bushings = (*self.bushings, *bushings)
        index = {n: k for k, n in enumerate(self.body_names)}
        index[GROUND] = -1

        def mapper(body, point):
            return self.local(body, point)
        bint, bflt, bcurves = flatten_bushings(bushings, mapper, index)
        return replace(self, bint=bint, bflt=bflt, bcurves=bcurves, bushings=tuple(bushings))

    def load_forces(self, state: State, loads: list[PointLoad]) -> np.ndarray:
        """Generalised forces (6 nb) of point loads at the current configuration.

        Parameters
        ----------
        state : State
            The configuration.
        loads : list of PointLoad
            The point loads (N, N m); loads on the ground are ignored.
        """
        q = np.zeros(6 * self.nb)
        for load in loads:
            b = self.index(load.body)
            if b < 0:
                continue
            at = self.point(state, load.body, self.local(load.body, load.point))
            force = np.asarray(load.force, float)
            q[6 * b:6 * b + 3] += force
            q[6 * b + 3:6 * b + 6] += np.cross(at - state.r[b], force) + np.asarray(load.moment, float)
        return q
