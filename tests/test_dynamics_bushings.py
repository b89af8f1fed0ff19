"""Bushings: the large-rotation deflection, the rigid limit, and the bushing variant model file.

Outside references: the rotation-vector formula (a rotation by theta about a unit axis n has the
rotation vector theta n exactly, any theta < pi); the rigid-joint corner (spherical + inline
pivots) as the limit of stiffening bushings (the compliance error is O(1/k)); the drive itself
(the wheel centre's prescribed x, y, z are met).
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from roadload import mbs, suspension
from roadload.errors import FileFormatError
from roadload.mbs import _integrator as integrator
from roadload.mbs._bushing import Bushing, rotation_vector
from roadload.mbs._dynamics import DynamicSystem
from roadload.signals import Signal
from roadload.suspension._bushings import PIVOTS
from roadload.suspension._simulate import simulate

BASE = "examples/models/front_double_wishbone.toml"
VARIANT = "examples/models/front_double_wishbone_bushings.toml"


@pytest.mark.parametrize("angle", [0.3, 2.0, 3.0])
def test_torsion_is_exact_at_large_rotation(angle):
    """Body b turned by angle about the bushing axis (not small): the restoring moment is
    -k_rz angle about that axis and there is no force, to round-off (the generalised force of the
    body, whose centre of mass is the bushing point). Attitudes from scipy's exponential map, an
    independent implementation."""
    m = mbs.Model("b", gravity=(0, 0, 0))
    m.add_body("arm", 1.0, (0.0, 0.0, 0.0), inertia=(1, 1, 1))
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    bu = Bushing("bush", "ground", "arm", (0.0, 0.0, 0.0), stiffness=[1e6, 1e6, 1e6, 10.0, 20.0, 300.0],
                 axis=axis)
    system = DynamicSystem.build(m, bushings=[bu])
    xyzw = Rotation.from_rotvec(angle * axis).as_quat()
    p = np.array([[xyzw[3], xyzw[0], xyzw[1], xyzw[2]]])  # Euler parameters e0 first
    q = integrator.applied(np.zeros((1, 3)), p, np.zeros((1, 6)), system.tabs, np.zeros(1), np.zeros(1))
    assert np.allclose(q[0:3], 0.0, atol=1e-9)
    assert np.allclose(q[3:6], -300.0 * angle * axis, rtol=1e-12, atol=1e-9)
    rot = Rotation.from_rotvec([0.2, -1.1, 2.5]).as_matrix()
    assert np.allclose(rotation_vector(rot), [0.2, -1.1, 2.5], atol=1e-12)


def _bushings(susp, scale):
    """Bushings at the four pivots with the rigid model's freedoms: no rotational rates and no
    axial rate at the rear pivots (the rigid model's inline joints carry no axial force)."""
    out = {}
    for name, arm in PIVOTS.items():
        hp = susp.hardpoints
        k = scale * np.array([5e6, 5e6, 0.0 if name.endswith("rear") else 1e6, 0.0, 0.0, 0.0])
        out[name] = Bushing(name, "ground", arm, hp[name], k, damping=k * 1e-4,
                            axis=hp[f"{arm}_rear"] - hp[f"{arm}_front"])
    return out


def test_reactions_converge_to_the_rigid_joint_model_as_the_bushings_stiffen():
    """4 Hz wheel-centre motion 0..20 mm: the largest difference of the ball-joint, tie-rod and
    pivot forces from the rigid corner, relative to each element's peak, falls about 10x per 10x
    stiffness (O(1/k): measured 0.9 %, 0.08 %, 0.01 % at 1x, 10x, 100x the nominal rates) and
    stays below 0.1 % at 1000x, where the stiff modes (~20 kHz) meet the integrator's floor. The drive starts with zero
    velocity and acceleration: the static start of a compliant model is then consistent (a drive
    that accelerates at t0 would ring the bushing modes, which the rigid model does not have)."""
    susp = replace(suspension.load(BASE), damping=0.0, bushings={})  # rigid pivots
    rate = 1000.0
    t = np.arange(601) / rate
    z = 0.005 * (1.0 - np.cos(2 * np.pi * 4.0 * t)) ** 2
    drive = Signal.from_channels({"wheel_center_z": z}, rate, units={"wheel_center_z": "m"})
    # Newton tolerance 1e-9 (default 1e-8): its floor must sit below the 1e-4 compliance error
    rigid = simulate(susp, drive, tol=1e-9)
    names = ("lca_outer", "uca_outer", "tierod", "lca_front", "lca_rear", "uca_front", "uca_rear")
    errors = []
    for scale in (1.0, 10.0, 100.0, 1000.0):
        soft = simulate(susp, drive, bushings=_bushings(susp, scale), tol=1e-9)
        errors.append(max(np.abs(soft[n].data[:, 0:3] - rigid[n].data[:, 0:3]).max()
                          / np.abs(rigid[n].data[:, 0:3]).max() for n in names))
    errors = np.array(errors)
    assert np.all(errors[:2] / errors[1:3] > 5.0)  # ~10x per decade: O(1/k)
    assert errors[0] < 0.02 and errors[2] < 1e-3 and errors[3] < 1e-3


def test_bushing_variant_follows_a_three_axis_wheel_centre_drive():
    """The example bushing file: x, y, z wheel-centre motions become motions (the wheel centre
    meets them to 1e-9 m); the pivots report bushing forces ON the arms."""
    susp = suspension.load(VARIANT)
    assert set(susp.bushings) == set(PIVOTS)
    rate = 1000.0
    t = np.arange(401) / rate
    motion = {"wheel_center_z": 0.01 * (1 - np.cos(2 * np.pi * 3 * t)),
              "wheel_center_x": 0.001 * (1 - np.cos(2 * np.pi * 5 * t)),
              "wheel_center_y": 0.0005 * (1 - np.cos(2 * np.pi * 7 * t))}
    drive = Signal.from_channels(motion, rate, units={k: "m" for k in motion})
    h = simulate(susp, drive, keep_states=True)
    assert h.ignored == ()
    corner = suspension.build(susp)
    res = h.result
    for k in (0, 100, 250, 400):
        wc = corner.point(res.state(k), "upright", corner.hardpoints["wheel_center"])
        moved = wc - corner.hardpoints["wheel_center"]
        assert np.allclose(moved, [motion["wheel_center_x"][k], motion["wheel_center_y"][k],
                                   motion["wheel_center_z"][k]], atol=1e-9)
    assert np.abs(h["lca_front"]["fy"]).max() > 100.0  # the bushing carries load
    rigid = simulate(suspension.load(BASE), drive, bushings={})  # rigid pivots
    assert rigid.ignored == ("wheel_center_x", "wheel_center_y")


def test_bad_bushing_section_names_the_key(tmp_path):
    text = open(VARIANT).read().replace("[bushings.uca_rear]", "[bushings.uca_middle]")
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(FileFormatError, match="bushings.uca_middle"):
        suspension.load(path)
    text = open(VARIANT).read().replace("stiffness = [4.0e6, 4.0e6, 0.8e6, 800.0, 800.0, 150.0]",
                                        "stiffness = [4.0e6, 4.0e6]", 1)
    path.write_text(text)
    with pytest.raises(FileFormatError, match="stiffness"):
        suspension.load(path)


def test_anti_roll_bar_as_a_torsion_spring_adds_its_virtual_work_to_the_wheel_load():
    """A torsion spring k about the lower arm's pivot axis (an anti-roll bar on one corner): at a
    slow 10 mm lift the extra wheel-centre force is k theta dtheta/dz (virtual work), theta the
    arm's rotation about the axis (rotation vector of its attitude) and dtheta/dz from the
    velocity solution of mbs.kinematics; within 0.2 % (inertia and damping of a 2 s lift)."""
    from roadload.mbs._bushing import torsion_spring

    susp = replace(suspension.load(BASE), damping=0.0, bushings={})  # rigid pivots
    hp = susp.hardpoints
    axis = hp["lca_rear"] - hp["lca_front"]
    axis = axis / np.linalg.norm(axis)
    k = 3000.0
    bar = torsion_spring("anti_roll_bar", "ground", "lca", hp["lca_front"], axis, k)
    rate = 200.0
    t = np.arange(401) / rate
    z = 0.005 * (1 - np.cos(np.pi * t / 2.0))
    drive = Signal.from_channels({"wheel_center_z": z}, rate, units={"wheel_center_z": "m"})
    plain = simulate(susp, drive)
    with_bar = simulate(susp, drive, bushings={"anti_roll_bar": bar}, keep_states=True)
    state = with_bar.result.state(t.size - 1)
    cm = with_bar.result.system.model
    lca = cm.index("lca")
    theta = rotation_vector(cm.rotation(state, "lca")) @ axis
    corner = suspension.build(susp)
    dtheta = mbs.solve_velocity(corner.compiled, state, [1.0, 0.0])[corner.compiled.index("lca"), 3:6] @ axis
    extra = with_bar["wheel_center"]["fz"][-1] - plain["wheel_center"]["fz"][-1]
    assert lca >= 0 and abs(theta) > 0.01
    assert extra == pytest.approx(k * theta * dtheta, rel=2e-3)
    assert with_bar["anti_roll_bar"]["mz"].size == t.size


def test_fade_in_gives_a_compliant_model_a_consistent_start():
    """A drive that accelerates at t0 (z = A (1 - cos)) rings the bushing modes of a static start
    (6 % off the rigid model's tie-rod force at 100x rates); faded in over 0.25 s (quintic
    smoothstep, one period of the 4 Hz motion) the bushing corner tracks the equally faded rigid
    corner within 0.01 % (measured 4e-5). A fade much shorter than the motion's period leaves a
    jerk step at its end that rings the stiff modes again (3 % at 0.1 s)."""
    susp = replace(suspension.load(BASE), damping=0.0, bushings={})  # rigid pivots
    rate = 1000.0
    t = np.arange(401) / rate
    drive = Signal.from_channels({"wheel_center_z": 0.01 * (1.0 - np.cos(2 * np.pi * 4.0 * t))}, rate,
                                 units={"wheel_center_z": "m"})
    stiff = _bushings(susp, 100.0)

    def worst(fade):
        rigid = simulate(susp, drive, tol=1e-9, fade_in=fade)
        soft = simulate(susp, drive, bushings=stiff, tol=1e-9, fade_in=fade)
        return max(np.abs(soft[n].data[:, 0:3] - rigid[n].data[:, 0:3]).max() / np.abs(rigid[n].data[:, 0:3]).max()
                   for n in ("lca_outer", "uca_outer", "tierod"))

    assert worst(0.0) > 0.01
    assert worst(0.25) < 1e-4
