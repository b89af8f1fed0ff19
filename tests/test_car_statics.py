"""The multibody car at rest on a flat road (roadload.car.static_solution).

Outside references: the conservation law of vertical equilibrium (the four tyre loads carry the
whole car's weight, m g, with the model's own masses summed independently of the solver) and the lever
rule of the CG (the front axle carries m g (l - a) / l with a the CG's distance behind the front axle,
from the vehicle file): Newton's laws for the rigid car, to 1e-6 and 0.1 %. The tolerances: the
Newton solution converges to 1e-10 of the largest force, so 1e-6 is met with room; the axle split
also moves with the CG's fore-aft shift as the car settles and pitches (the chassis' CG at 0.59 m
height moves 0.55 m x pitch), a few tenths of a millimetre here, 1e-4 of the split.
"""

from pathlib import Path

import numpy as np
import pytest

from roadload import car

VEHICLE = Path(__file__).resolve().parents[1] / "examples" / "models" / "vehicle_saloon.toml"
G = 9.81


@pytest.fixture(scope="module")
def vehicle():
    return car.build_vehicle(car.load_vehicle(VEHICLE))


@pytest.fixture(scope="module", params=["rolling", "vertical"])
def statics(vehicle, request):
    return car.static_solution(vehicle, tyres=request.param)


def test_wheel_loads_carry_the_weight(vehicle, statics):
    weight = G * sum(b.mass for b in vehicle.model.bodies.values())
    assert sum(statics.wheel_loads.values()) == pytest.approx(weight, rel=1e-6)


def test_axle_split_is_the_cg_lever_rule(vehicle, statics):
    spec = vehicle.spec
    axles = statics.axle_loads()
    front_share = axles["front"] / (axles["front"] + axles["rear"])
    assert front_share == pytest.approx((spec.wheelbase - spec.cg_to_front) / spec.wheelbase, rel=1e-3)
    # left and right alike (the car is symmetric)
    assert statics.wheel_loads["fl"] == pytest.approx(statics.wheel_loads["fr"], rel=1e-9)
    assert statics.wheel_loads["rl"] == pytest.approx(statics.wheel_loads["rr"], rel=1e-9)


def test_the_holds_carry_nothing_on_a_level_road(vehicle, statics):
    """Nothing pushes a car at rest on a level road along or sideways: the drivers that hold its x, y and
    yaw (the tyres have no horizontal stiffness at rest) carry zero, to the solver's tolerance."""
    weight = G * vehicle.total_mass
    assert abs(statics.holding["x"]) < 1e-8 * weight and abs(statics.holding["y"]) < 1e-8 * weight
    assert abs(statics.holding["yaw"]) < 1e-8 * weight


def test_on_a_slope_the_holds_carry_the_downhill_weight(vehicle):
    """On a road rising 5 % in x the rolling tyres push along their normals; equilibrium of the whole car
    (Newton: tyre normals N n, the horizontal hold H, the weight W) gives H = W tan(theta) = 0.05 W and
    the tyres' vertical components W."""
    from roadload import mbs
    x = np.arange(-10.0, 10.01, 0.5)
    surface = mbs.RoadSurface(-10.0, 0.5, -3.0, 3.0, np.outer(0.05 * x, np.ones(3)))
    slope = car.static_solution(vehicle, surface)
    weight = G * vehicle.total_mass
    assert slope.holding["x"] == pytest.approx(0.05 * weight, rel=1e-6)
    assert sum(slope.wheel_loads.values()) == pytest.approx(weight, rel=1e-6)


def test_static_equilibrium_is_the_state(vehicle):
    state = car.static_equilibrium(vehicle)
    assert state.r == pytest.approx(car.static_solution(vehicle, tyres="rolling").state.r, abs=1e-12)
    # the rolling tyres push at the contact point, the point followers at the wheel centre: the same
    # vertical stiffness, so the two equilibria lie within a fraction of a millimetre
    vertical = car.static_solution(vehicle, tyres="vertical").state
    assert state.r == pytest.approx(vertical.r, abs=5e-4)


def test_compliant_front_with_force_curves_carries_the_weight():
    """The corner file with bushings and a non-linear spring, damper and stops: the same laws hold."""
    from roadload._io import read_toml
    raw = read_toml(VEHICLE, "vehicle file")
    raw["corners"]["front"] = {"model": "front_double_wishbone_bushings.toml", "bushings": True}
    compliant = car.build_vehicle(car.vehicle_from_dict(raw, where="compliant", base=VEHICLE.parent))
    assert {c.name for c in compliant.curve_elements} == {f"{c}.{e}" for c in ("fl", "fr")
                                                          for e in ("damper", "bump_stop", "rebound_stop")}
    assert "fl.damper" not in {e.name for e in compliant.model.elements}   # the curve replaces it
    assert any(b.name == "fl.lca_front" for b in compliant.model.bushings)
    statics = car.static_solution(compliant)
    weight = G * compliant.total_mass
    assert sum(statics.wheel_loads.values()) == pytest.approx(weight, rel=1e-6)
    axles = statics.axle_loads()
    spec = compliant.spec
    assert axles["front"] / weight == pytest.approx((spec.wheelbase - spec.cg_to_front) / spec.wheelbase, rel=1e-3)


def test_rest_state_is_an_equilibrium_of_the_free_rolling_car(vehicle):
    """The start of a run: the car with its rolling tyres and wheel torques and nothing holding it (the
    system a run integrates) is in equilibrium at the static state, its residual Q - Phi_q^T lambda
    (lambda by least squares over the car's own joints) within 1e-8 of the weight: Newton's first law
    for every body."""
    from roadload.mbs import _integrator as integrator
    from roadload.mbs import _kernels as kernels
    system = vehicle.dynamic_system()
    assert [t.name for t in system.rolling_tyres] == [f"{c}.tyre" for c in ("fl", "fr", "rl", "rr")]
    assert [t.name for t in system.torques] == [f"{c}.wheel_torque" for c in ("fl", "fr", "rl", "rr")]
    cm = system.model
    state = car.static_equilibrium(vehicle)
    inputs = np.zeros(system.n_inputs)
    q = integrator.applied(state.r, state.p, np.zeros((cm.nb, 6)), system.static_tabs, inputs, inputs)
    jac = kernels.constraint_jacobian(state.r, state.p, cm.pint, cm.pflt, cm.m)
    lam = np.linalg.lstsq(jac.T, q, rcond=None)[0]
    assert np.max(np.abs(q - jac.T @ lam)) < 1e-8 * G * vehicle.total_mass


def test_macpherson_front_the_same_laws():
    """Another front template (the MacPherson strut file; its rack, strut rod and top mount on the chassis):
    the weight and the CG's lever rule hold as for the double wishbone."""
    from roadload._io import read_toml
    raw = read_toml(VEHICLE, "vehicle file")
    raw["corners"]["front"] = {"model": "front_macpherson.toml"}
    strut = car.build_vehicle(car.vehicle_from_dict(raw, where="macpherson", base=VEHICLE.parent))
    statics = car.static_solution(strut)
    weight = G * strut.total_mass
    assert sum(statics.wheel_loads.values()) == pytest.approx(weight, rel=1e-6)
    assert statics.axle_loads()["front"] / weight == pytest.approx(0.55, rel=1e-3)


def test_the_example_stands_at_its_design_trim(vehicle):
    """The trim (the vehicle file's spring_preload keys, roadload.car.trim_preloads): on its rolling tyres the
    example saloon stands at its corner files' design position, every wheel centre within 0.01 mm of it
    relative to the chassis (the reference: the corner files' hardpoints; the trim's own tolerance). Its CG
    then stands at the file's cg_height within what the tyres add: the wheel centres stand above the files'
    320 mm loaded radius by the MF tyres' deflection at these loads (1.2 mm), and the whole car's CG rises
    with them (2 mm allowed; 1.2 mm measured)."""
    statics = car.static_solution(vehicle)
    assert max(abs(t) for t in statics.travel.values()) < 1e-5, statics.travel
    cm = vehicle.model.compile()
    centres = [cm.point(statics.state, vehicle.wheels[c], cm.local(vehicle.wheels[c], vehicle.wheel_centers[c]))[2]
               - vehicle.wheel_centers[c][2] for c in vehicle.corners]
    assert statics.cg_height - vehicle.spec.cg_height == pytest.approx(float(np.mean(centres)), abs=5e-4)
    assert abs(statics.cg_height - vehicle.spec.cg_height) < 2e-3


@pytest.fixture(scope="module")
def untrimmed():
    """The saloon on its corner files' own spring preloads (the vehicle file's spring_preload keys left out)."""
    from roadload._io import read_toml

    raw = read_toml(VEHICLE, "vehicle file")
    for axle in ("front", "rear"):
        raw["corners"][axle].pop("spring_preload")
    return car.vehicle_from_dict(raw, where="untrimmed", base=VEHICLE.parent)


def test_the_trim_error_is_reported(untrimmed):
    """On the corner files' preloads (each holds its file's corner_load at the design position, the car puts
    less on the wheels) the statics report the car standing high: the travel from design, against the corner
    kinematics' own figure (an independent second method): the load the spring holds at the design position
    (roadload.suspension.kinematics' wheel_load_z at zero travel) less the car's wheel load, over the wheel
    rate, within 5 % (the rate changes over the travel; 1-2 % measured)."""
    from roadload import suspension

    built = car.build_vehicle(untrimmed)
    statics = car.static_solution(built)
    for corner in ("fl", "rl"):
        axle = built.axle(corner)
        table = suspension.kinematics(untrimmed.corners[axle], np.array([-0.004, 0.0, 0.004]))
        held = float(table["wheel_load_z"].to_numpy()[1])
        rate = float(table["wheel_rate"].to_numpy()[1])
        hand = -(held - statics.wheel_loads[corner]) / rate
        assert hand < -5e-3  # the car stands more than 5 mm above its design position
        assert statics.travel[corner] == pytest.approx(hand, rel=0.05)
    assert statics.cg_height > untrimmed.cg_height + 5e-3


def test_trim_preloads_give_the_example_file_its_preloads(untrimmed, vehicle):
    """roadload.car.trim_preloads from the corner files' preloads finds the example's spring_preload keys (to
    their 0.1 N rounding, 0.5 N: about 0.01 mm of travel)."""
    from roadload.car._vehicle_file import spring_preload

    found = car.trim_preloads(untrimmed)
    for axle in ("front", "rear"):
        assert found[axle] == pytest.approx(spring_preload(vehicle.spec.corners[axle]), abs=0.5)


def test_spring_preload_of_a_force_curve_spring_is_refused(monkeypatch):
    """A corner whose spring is a force curve has no preload to set: the key is refused, naming it."""
    from dataclasses import replace

    import roadload.car._vehicle_file as vehicle_file
    from roadload._io import read_toml
    from roadload.errors import FileFormatError

    original = vehicle_file._corner
    monkeypatch.setattr(vehicle_file, "_corner",
                        lambda *args, **kwargs: replace(original(*args, **kwargs), force_curves={"spring": {}}))
    with pytest.raises(FileFormatError, match="corners.front.spring_preload"):
        car.vehicle_from_dict(read_toml(VEHICLE, "vehicle file"), where="saloon", base=VEHICLE.parent)


def test_the_held_model_is_made_once_and_again_after_a_change():
    """The statics' held model (the car's model plus its seven holds) is kept on the vehicle: a second solution
    takes the same compiled model and gives the same equilibrium bit for bit as a freshly built car (an
    independent build of the same file); a body added to the car's model afterwards is in the next one."""
    from roadload.car._statics import held_model

    mine = car.build_vehicle(car.load_vehicle(VEHICLE))
    first = car.static_solution(mine)
    held = held_model(mine)
    again = car.static_solution(mine)
    assert held_model(mine) is held
    fresh = car.static_solution(car.build_vehicle(car.load_vehicle(VEHICLE)))
    for state in (again.state, fresh.state):
        np.testing.assert_array_equal(state.r, first.state.r)
        np.testing.assert_array_equal(state.p, first.state.p)
    assert [d.name for d in held.drivers][-7:] == ["hold_x", "hold_y", "hold_yaw"] + [
        f"hold_{c}_spin" for c in mine.corners]
    mine.model.add_body("ballast", 10.0, (-1.0, 0.0, 0.5), inertia=(0.1, 0.1, 0.1))
    changed = held_model(mine)
    assert changed is not held and "ballast" in changed.body_names and "ballast" not in held.body_names
