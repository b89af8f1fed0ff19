"""Joint definitions: what each joint constrains, as primitives of :mod:`roadload.mbs._kernels`.

A joint joins a *parent* (nearer the chassis, or the ground) and a *child* body at a point given
in global coordinates at the design (assembly) position; axes are global directions at that
position. Each joint type expands into primitives whose equations hold at the design position by
construction (Haug ch. 9; [SuspensionLoadsMethod] eq. 2-4):

=============  ====  ===========================================================================
type           eqs   primitives
=============  ====  ===========================================================================
spherical      3     SPH at the point                                        (SuspensionLoadsMethod, eq. 2)
universal      4     SPH + DOT1(s_parent, s_child), the two pin axes at 90 deg  (eq. 3)
revolute       5     SPH + DOT1(f_p, h_c) + DOT1(g_p, h_c), h the axis
cylindrical    4     DOT1(f_p, h_c) + DOT1(g_p, h_c) + DOT2(f_p, d) + DOT2(g_p, d)
translational  5     cylindrical + DOT1(f_p, g_c): no rotation about the axis    (eq. 4)
inline         2     DOT2(f_p, d) + DOT2(g_p, d): the child point stays on the parent's line
fixed          6     SPH + DOT1(f_p, g_c) + DOT1(g_p, h_c) + DOT1(h_p, f_c)
distance       1     DIST: ``|P_child - P_parent|`` = length (a massless link or tie rod)
=============  ====  ===========================================================================

``f, g, h`` is a right-handed frame with ``h`` along the joint axis.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from roadload.errors import ModelError
from roadload.mbs._kernels import ANGLE, DIST, DOT1, DOT2, SPH

JOINT_EQUATIONS = {
    "spherical": ("x", "y", "z"),
    "universal": ("x", "y", "z", "pins"),
    "revolute": ("x", "y", "z", "axis_f", "axis_g"),
    "cylindrical": ("axis_f", "axis_g", "offset_f", "offset_g"),
    "translational": ("axis_f", "axis_g", "offset_f", "offset_g", "twist"),
    "inline": ("offset_f", "offset_g"),
    "fixed": ("x", "y", "z", "rot_fg", "rot_gh", "rot_hf"),
    "distance": ("length",),
}


def _unit(vector, what: str) -> np.ndarray:
    vector = np.asarray(vector, dtype=float).reshape(3)
    norm = float(np.linalg.norm(vector))
    if not np.isfinite(norm) or norm < 1e-12:
        raise ModelError(f"{what}: a direction of zero length or not finite ({vector.tolist()})")
    return vector / norm


def axis_frame(axis, what: str = "joint axis") -> np.ndarray:
    """Right-handed frame (3, 3) with columns f, g, h and h along ``axis``."""
    h = _unit(axis, what)
    helper = np.array([1.0, 0.0, 0.0]) if abs(h[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    f = np.cross(helper, h)
    f /= np.linalg.norm(f)
    g = np.cross(h, f)
    return np.column_stack([f, g, h])


@dataclass(frozen=True)
class Joint:
    """A joint between ``parent`` and ``child`` (body names; ``"ground"`` for the ground).

    Parameters
    ----------
    name : str
        Element name, used in reactions and errors (e.g. ``lca_outer``).
    kind : str
        One of ``spherical universal revolute cylindrical translational inline fixed distance``.
    parent, child : str
        Body names. Reactions are reported ON the child FROM the parent by default.
    point : (3,) m
        Joint point, global, at the design position (for ``distance``: the parent end).
    axis : (3,) optional
        Joint axis (revolute, cylindrical, translational, inline) or the parent pin axis
        (universal).
    axis_child : (3,) optional
        The child pin axis (universal only); must be perpendicular to ``axis``.
    point_child : (3,) m, optional
        The child end of a ``distance`` link.
    length : float, optional
        Length of a ``distance`` link; default the design distance.
    """

    name: str
    kind: str
    parent: str
    child: str
    point: np.ndarray
    axis: np.ndarray | None = None
    axis_child: np.ndarray | None = None
    point_child: np.ndarray | None = None
    length: float | None = None
    frame: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.kind not in JOINT_EQUATIONS:
            raise ModelError(f"joint '{self.name}': unknown type '{self.kind}'; "
                             f"accepted: {', '.join(JOINT_EQUATIONS)}")
        object.__setattr__(self, "point", _point(self.point, f"joint '{self.name}' point"))
        needs_axis = self.kind in ("revolute", "cylindrical", "translational", "inline", "universal")
        if needs_axis and self.axis is None:
            raise ModelError(f"joint '{self.name}' ({self.kind}) needs an axis")
        if self.kind == "universal":
            if self.axis_child is None:
                raise ModelError(f"universal joint '{self.name}' needs axis_child (the second pin)")
            a, b = _unit(self.axis, self.name), _unit(self.axis_child, self.name)
            if abs(a @ b) > 1e-9:
                raise ModelError(f"universal joint '{self.name}': the pin axes must be perpendicular "
                                 f"(cosine {a @ b:.3g})")
        if self.kind == "distance":
            if self.point_child is None:
                raise ModelError(f"distance link '{self.name}' needs point_child (its second end)")
            object.__setattr__(self, "point_child", _point(self.point_child, f"link '{self.name}'"))
            if np.linalg.norm(self.point_child - self.point) < 1e-9:
                raise ModelError(f"distance link '{self.name}': its two ends coincide")
        axis = self.axis if self.axis is not None else (0.0, 0.0, 1.0)
        object.__setattr__(self, "frame", axis_frame(axis, f"joint '{self.name}' axis"))

    @property
    def equations(self) -> tuple[str, ...]:
        """Names of this joint's constraint equations, in row order."""
        return JOINT_EQUATIONS[self.kind]

    def primitives(self, to_parent, to_child) -> list[tuple[int, np.ndarray]]:
        """(kind, 16 floats) per primitive; ``to_*`` map global points/directions to body frames.

        ``to_x(point=None, direction=None)`` returns the body-frame vector.

        Parameters
        ----------
        to_parent : callable
            ``to_parent(point=None, direction=None)``: the parent-frame vector of a global point or direction.
        to_child : callable
            The same for the child frame.
        """
        f, g, h = self.frame.T
        point_p, point_c = to_parent(point=self.point), to_child(point=self.point)

        def prim(kind, a_i=None, a_j=None, u=None, v=None, w=None, c=0.0):
            row = np.zeros(16)
            row[0:3] = point_p if a_i is None else a_i
            row[3:6] = point_c if a_j is None else a_j
            if u is not None:
                row[6:9] = to_parent(direction=u)
            if v is not None:
                row[9:12] = to_child(direction=v)
            if w is not None:
                row[12:15] = to_parent(direction=w)
            row[15] = c
            return kind, row

        kind = self.kind
        if kind == "spherical":
            return [prim(SPH)]
        if kind == "universal":
            return [prim(SPH), prim(DOT1, u=_unit(self.axis, ""), v=_unit(self.axis_child, ""))]
        if kind == "revolute":
            return [prim(SPH), prim(DOT1, u=f, v=h), prim(DOT1, u=g, v=h)]
        if kind in ("cylindrical", "translational"):
            out = [prim(DOT1, u=f, v=h), prim(DOT1, u=g, v=h), prim(DOT2, u=f), prim(DOT2, u=g)]
            if kind == "translational":
                out.append(prim(DOT1, u=f, v=g))
            return out
        if kind == "inline":
            return [prim(DOT2, u=f), prim(DOT2, u=g)]
        if kind == "fixed":
            return [prim(SPH), prim(DOT1, u=f, v=g), prim(DOT1, u=g, v=h), prim(DOT1, u=h, v=f)]
        # distance
        length = float(np.linalg.norm(self.point_child - self.point)) if self.length is None else self.length
        if not length > 0:
            raise ModelError(f"distance link '{self.name}': length must be > 0, got {length}")
        return [prim(DIST, a_j=to_child(point=self.point_child), c=length)]


@dataclass(frozen=True)
class Driver:
    """A prescribed coordinate: ``s(t)`` = displacement from the design position.

    ``kind='point'``: the coordinate of the child's ``point`` along ``direction`` (fixed on the
    parent, normally the ground) measured from the parent's point, minus its design value
    (wheel-centre height, rack travel). ``kind='angle'``: the rotation of the child relative to the
    parent about ``direction`` (a revolute's axis), in rad from the design position.

    ``function`` (optional) gives s(t) for time-driven analyses; ``velocity`` and ``acceleration``
    its derivatives (central differences of ``function`` when omitted). Without ``function`` the
    driver is a sweep parameter whose value is passed to the solver.

    Parameters
    ----------
    name : str
        Name of the driver (unique in the model).
    parent : str
        The body the direction is fixed to (normally ``'ground'``).
    child : str
        The body whose point or rotation is prescribed.
    point : numpy.ndarray
        The driven point, m, global at the design position, shape ``(3,)``.
    direction : numpy.ndarray
        Direction of the coordinate (``'point'``) or the rotation axis (``'angle'``), fixed on the
        parent, shape ``(3,)``; normalised.
    kind : {'point', 'angle'}
        A displacement along ``direction`` (m) or a rotation about it (rad).
    function : callable, optional
        ``s(t)``: the prescribed displacement (m or rad) at time t (s); None for a sweep parameter.
    velocity : callable, optional
        ``s'(t)``, m/s or rad/s; default central differences of ``function``.
    acceleration : callable, optional
        ``s''(t)``, m/s^2 or rad/s^2; default central differences of ``function``.
    """

    name: str
    parent: str
    child: str
    point: np.ndarray
    direction: np.ndarray
    kind: str = "point"
    function: object = None
    velocity: object = None
    acceleration: object = None

    def __post_init__(self) -> None:
        if self.kind not in ("point", "angle"):
            raise ModelError(f"driver '{self.name}': kind must be 'point' or 'angle', got '{self.kind}'")
        object.__setattr__(self, "point", _point(self.point, f"driver '{self.name}' point"))
        object.__setattr__(self, "direction", _unit(self.direction, f"driver '{self.name}' direction"))

    def primitive(self, to_parent, to_child, index: int) -> tuple[int, np.ndarray]:
        """(kind, 16 floats) of the driver's constraint primitive; ``to_*`` as in :meth:`Joint.primitives`.

        Parameters
        ----------
        to_parent : callable
            ``to_parent(point=None, direction=None)``: the parent-frame vector of a global point or direction.
        to_child : callable
            The same for the child frame.
        index : int
            Index of the driver among the model's drivers.
        """
        row = np.zeros(16)
        if self.kind == "point":
            row[0:3] = to_parent(point=self.point)
            row[3:6] = to_child(point=self.point)
            row[6:9] = to_parent(direction=self.direction)
            return DOT2, row
        f, g, _ = axis_frame(self.direction, f"driver '{self.name}' axis").T
        row[6:9] = to_parent(direction=f)
        row[9:12] = to_child(direction=f)
        row[12:15] = to_parent(direction=g)
        return ANGLE, row

    def state(self, time: float, step: float = 1e-4) -> tuple[float, float, float]:
        """(s, s', s'') at ``time`` from ``function`` (a ModelError if there is none).

        Parameters
        ----------
        time : float
            Time, s.
        step : float
            Step of the central differences when ``velocity`` or ``acceleration`` is not given, s.
        """
        if self.function is None:
            raise ModelError(f"driver '{self.name}' has no function of time; give its value instead")
        fun = self.function
        value = float(fun(time))
        vel = (float(self.velocity(time)) if self.velocity
               else (fun(time + step) - fun(time - step)) / (2 * step))
        acc = (float(self.acceleration(time)) if self.acceleration
               else (fun(time + step) - 2 * value + fun(time - step)) / step**2)
        return value, float(vel), float(acc)


def _point(value, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ModelError(f"{what}: expected 3 finite coordinates in m, got {np.asarray(value).tolist()}")
    return arr
