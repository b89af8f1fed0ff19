"""Hydropneumatic gas spring, [Rehnberg2008] eq. 4-5 and figure 16."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload.errors import InputError
from roadload.vehicle._gas_spring import GasSpring, gas_spring_force, gas_spring_stiffness
from roadload.vehicle._half_car import HalfCar

# [Rehnberg2008] figure 16: 7 l accumulator, 9 bar, 75 kN normal load, 0.125 m piston
FIG16 = dict(piston_diameter=0.125, precharge_pressure=9e5, precharge_volume=7e-3, static_force=75e3)


@pytest.mark.parametrize("kappa", [1.0, 1.4])
def test_stiffness_is_derivative_of_force(kappa):
    """k(x) = dF/dx against a central difference, h = 1e-6 m. The truncation error h^2 F'''/6
    relative to k is h^2 (kappa+1)(kappa+2) (A/V)^2 / 6 <= 5e-9 down to V = 0.2 V0
    ((A/V)^2 <= 3.6e3 m^-2); the round-off eps F / h relative to k is below 1e-10: tolerance
    1e-7 relative."""
    spring = GasSpring.from_precharge(**FIG16, polytropic_exponent=kappa)
    x = np.linspace(-0.3, 0.8 * spring.max_compression, 9)
    h = 1e-6
    numeric = (spring.force(x + h) - spring.force(x - h)) / (2 * h)
    np.testing.assert_allclose(spring.stiffness(x), numeric, rtol=1e-7)
    assert spring.stiffness(0.0) == pytest.approx(spring.linear_stiffness, rel=1e-14)
    for xi in x:
        assert gas_spring_force(
            xi, spring.piston_area, spring.static_pressure, spring.static_volume, kappa
        ) == (pytest.approx(float(spring.force(xi)), rel=1e-14))
        assert gas_spring_stiffness(
            xi, spring.piston_area, spring.static_pressure, spring.static_volume, kappa
        ) == pytest.approx(float(spring.stiffness(xi)), rel=1e-14)


def test_eq5_forms_agree():
    """kappa N^2/(p0 V0) = kappa p0 A^2 / V0 with N = p0 A (the algebra behind eq. 5)."""
    s = GasSpring(piston_area=0.01, static_pressure=5e6, static_volume=2e-3, polytropic_exponent=1.3)
    assert s.linear_stiffness == pytest.approx(1.3 * 5e6 * 0.01**2 / 2e-3, rel=1e-14)


def test_figure16_case():
    """[Rehnberg2008] figure 16 (7 l, 9 bar, 75 kN, 0.125 m piston). The thesis gives the curve only
    (force 0-200 kN over a 0.4 m deflection axis), no number. Hand calculation: A = pi 0.125^2/4
    = 0.0122718 m^2; static pressure N/A = 61.115 bar; isothermal gas volume 7 l * 9/61.115 =
    1.03084 l; k_lin = N^2 / (p0 V0) = 75e3^2 / (61.115e5 * 1.03084e-3) = 892.86 kN/m (which
    equals N^2 / (p_pre V_pre) = 75e3^2 / (9e5 * 7e-3): for kappa = 1 p0 V0 is the precharge
    product). Adiabatic (1.4): V0 = 7 l (9/61.115)^(1/1.4) = 1.7819 l, k_lin = 1.4 N^2/(p0 V0) =
    723.14 kN/m. Tolerance 1e-4 relative (the hand values are rounded to 5 digits)."""
    iso = GasSpring.from_precharge(**FIG16, polytropic_exponent=1.0)
    assert iso.piston_area == pytest.approx(0.0122718, rel=1e-5)
    assert iso.static_pressure == pytest.approx(61.115e5, rel=1e-4)
    assert iso.static_volume == pytest.approx(1.03084e-3, rel=1e-4)
    assert iso.linear_stiffness == pytest.approx(892.86e3, rel=1e-4)
    assert iso.linear_stiffness == pytest.approx(75e3**2 / (9e5 * 7e-3), rel=1e-12)
    adi = GasSpring.from_precharge(**FIG16, polytropic_exponent=1.4)
    assert adi.static_volume == pytest.approx(1.7819e-3, rel=1e-4)
    assert adi.linear_stiffness == pytest.approx(723.14e3, rel=1e-4)
    # the force at the static position is the 75 kN normal load; fully extended to the
    # precharge volume the force falls to p_pre A = 11.04 kN
    assert float(iso.force(0.0)) == pytest.approx(75e3, rel=1e-12)
    x_pre = -(7e-3 - iso.static_volume) / iso.piston_area
    assert float(iso.force(x_pre)) == pytest.approx(9e5 * iso.piston_area, rel=1e-12)


def test_load_levelling_variants():
    """[Rehnberg2008] 4.4: constant volume keeps the ride frequency sqrt(k/(N/g)) independent of load;
    constant mass stiffens with load, k ~ N^(1 + 1/kappa) (isothermal: k ~ N^2, eq. 5)."""
    g = 9.81
    base = GasSpring.from_precharge(**FIG16, polytropic_exponent=1.0)
    loads = np.array([50e3, 75e3, 120e3])
    f_volume = [np.sqrt(base.at_load(n, mode="constant_volume").linear_stiffness / (n / g)) for n in loads]
    np.testing.assert_allclose(f_volume, f_volume[0], rtol=1e-12)
    k_mass = np.array([base.at_load(n, mode="constant_mass").linear_stiffness for n in loads])
    np.testing.assert_allclose(k_mass / k_mass[1], (loads / 75e3) ** 2, rtol=1e-12)
    adi = GasSpring.from_precharge(**FIG16, polytropic_exponent=1.4)
    k_adi = np.array([adi.at_load(n, mode="constant_mass").linear_stiffness for n in loads])
    np.testing.assert_allclose(k_adi / k_adi[1], (loads / 75e3) ** (1 + 1 / 1.4), rtol=1e-12)


@settings(max_examples=50, deadline=None)
@given(x=st.floats(-0.5, 0.08), kappa=st.floats(1.0, 1.4))
def test_polytropic_invariant(x, kappa):
    """p V^kappa stays p0 V0^kappa at every deflection (eq. 4)."""
    s = GasSpring.from_precharge(**FIG16, polytropic_exponent=kappa)
    invariant = float(s.pressure(x) * s.volume(x) ** kappa)
    assert invariant == pytest.approx(s.static_pressure * s.static_volume**kappa, rel=1e-12)


def test_bad_input():
    s = GasSpring.from_precharge(**FIG16)
    with pytest.raises(InputError, match="gas volume limit"):
        s.force(1.0)
    with pytest.raises(InputError, match="below the precharge"):
        GasSpring.from_precharge(0.125, 9e5, 7e-3, 5e3)
    with pytest.raises(InputError, match="mode"):
        s.at_load(80e3, mode="magic")


def test_gas_springs_in_half_car_loaded_wheel_loader():
    """[Rehnberg2008] section 4.4: body eigenfrequencies stay the same with load for constant-volume
    gas springs and rise for constant-mass ones. Wheel loader of [Rehnberg2008] Table 1 (22 t, 91 400
    kg m^2, L = 3.6 m, a = 2.428 m) loaded to 28 t with the inertia scaled alike (factor s):
    M scales by s; the static axle loads by s, so K scales by s for constant volume (frequencies
    unchanged) and by s^(1 + 1/kappa) for constant mass (frequencies times s^(1/(2 kappa))).
    Tolerance 1e-12 relative (round-off)."""
    g, m, iyy, a, wheelbase, kappa = 9.81, 22000.0, 91400.0, 2.428, 3.6, 1.4
    b = wheelbase - a
    front = GasSpring.from_precharge(0.125, 9e5, 7e-3, m * g * b / wheelbase, polytropic_exponent=kappa)
    rear = GasSpring.from_precharge(0.125, 9e5, 7e-3, m * g * a / wheelbase, polytropic_exponent=kappa)

    def car(mass, kf, kr):
        return HalfCar(
            sprung_mass=mass,
            pitch_inertia=iyy * mass / m,
            cg_to_front=a,
            cg_to_rear=b,
            front_stiffness=kf,
            rear_stiffness=kr,
        )

    unloaded = car(m, front.linear_stiffness, rear.linear_stiffness).modes().frequencies
    s = 28000.0 / m
    n_front, n_rear = s * front.static_force, s * rear.static_force
    by_volume = (
        car(
            28000.0,
            front.at_load(n_front, mode="constant_volume").linear_stiffness,
            rear.at_load(n_rear, mode="constant_volume").linear_stiffness,
        )
        .modes()
        .frequencies
    )
    by_mass = (
        car(28000.0, front.at_load(n_front).linear_stiffness, rear.at_load(n_rear).linear_stiffness)
        .modes()
        .frequencies
    )
    np.testing.assert_allclose(by_volume, unloaded, rtol=1e-12)
    np.testing.assert_allclose(by_mass, unloaded * s ** (1 / (2 * kappa)), rtol=1e-12)
