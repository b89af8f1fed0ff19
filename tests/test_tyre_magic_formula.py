"""Magic Formula MF 5.2 / 6.1 on the public MFeval example .tir files (tests/data/tyre/):
properties of the formula.

The comparison with forces computed by an independent implementation (MFeval) is in
test_tyre_mfeval.py. Here the forces are checked against properties of the formula
F = D sin(C atan(B x - E(B x - atan B x))) + SV (Rehnberg2008, eq. 3; Pacejka 2012 4.E9, 4.E19) with
the factors written out from the published coefficient equations:

* the curve passes through SV at x = 0, i.e. F(-SH) = SV;
* its slope there is B C D = K (4.E15, 4.E25; MF 5.2: PKY1 Fz0 sin(2 atan(Fz/(PKY2 Fz0))));
* its extreme is D + SV for C > 1 and E < 1 (4.E12, 4.E22).

ISO-W signs (MFeval's documented axis system, also asserted by MFeval_julia
test/test_phase4.jl): Fy(+alpha) < 0, Fx(+kappa) > 0.
"""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from roadload.errors import InputError
from roadload.tyre import MagicFormula, parse_tir, read_tir

DATA = Path(__file__).parent / "data" / "tyre"
FILES = {
    "5.2": "MagicFormula52_Parameters.tir",
    "6.1": "MagicFormula61_Parameters.tir",
    "6.2": "MagicFormula62_Parameters.tir",
}


@pytest.fixture(scope="module", params=list(FILES))
def tyre(request):
    tir = read_tir(DATA / FILES[request.param])
    return MagicFormula(tir), tir.parameters()


LOADS = (0.6, 1.0, 1.4)  # multiples of FNOMIN


def _lateral_factors(p, fz, version):
    """SH_y, SV_y, K_ya, D_y at zero camber and nominal pressure from the published equations."""
    fz0 = p["FNOMIN"]
    dfz = (fz - fz0) / fz0
    shy = p["PHY1"] + p["PHY2"] * dfz
    svy = fz * (p["PVY1"] + p["PVY2"] * dfz)
    pky4 = 2.0 if version == "5.2" else p["PKY4"]
    kya = p["PKY1"] * fz0 * np.sin(pky4 * np.arctan(fz / (p["PKY2"] * fz0)))
    dy = (p["PDY1"] + p["PDY2"] * dfz) * fz
    return shy, svy, kya, dy


def _longitudinal_factors(p, fz):
    fz0 = p["FNOMIN"]
    dfz = (fz - fz0) / fz0
    shx = p["PHX1"] + p["PHX2"] * dfz
    svx = fz * (p["PVX1"] + p["PVX2"] * dfz)
    kxk = fz * (p["PKX1"] + p["PKX2"] * dfz) * np.exp(p["PKX3"] * dfz)
    dx = (p["PDX1"] + p["PDX2"] * dfz) * fz
    return shx, svx, kxk, dx


@pytest.mark.parametrize("load", LOADS)
def test_pure_lateral_offset_slope_peak(tyre, load):
    """Fy0(-SHy) = SVy; dFy0/dalpha there = Kya; max |Fy0 - SVy| = |Dy|.

    Tolerances: offset and peak to 1e-9 relative (round-off of a few transcendental functions);
    the slope by a central difference with h = 1e-6 rad whose truncation error h^2 |F'''| / 6
    is below 1e-6 N/rad relative to K ~ 1e5 N/rad, so 1e-6 relative.
    """
    mf, p = tyre
    fz = load * p["FNOMIN"]
    shy, svy, kya, dy = _lateral_factors(p, fz, mf.version)
    a0 = -shy
    assert mf.fy0(fz, a0) == pytest.approx(svy, rel=1e-9, abs=1e-9)
    h = 1e-6
    slope = (mf.fy0(fz, a0 + h) - mf.fy0(fz, a0 - h)) / (2 * h)
    assert slope == pytest.approx(kya, rel=1e-6)
    assert mf.forces(fz, 0.0, a0).kya == pytest.approx(kya, rel=1e-12)
    # the peak on each side of the curve: |Fy0 - SVy| reaches |Dy| (C_y > 1 in all three files)
    assert p["PCY1"] > 1.0
    for side in (+1.0, -1.0):
        res = minimize_scalar(
            lambda a, side=side: -side * np.sign(kya) * (mf.fy0(fz, a) - svy),
            bounds=(a0, a0 + side * 1.2) if side > 0 else (a0 - 1.2, a0),
            method="bounded",
            options={"xatol": 1e-10},
        )
        assert -res.fun == pytest.approx(abs(dy), rel=1e-9)


@pytest.mark.parametrize("load", LOADS)
def test_pure_longitudinal_offset_slope_peak(tyre, load):
    """Fx0(-SHx) = SVx; dFx0/dkappa there = Kxk (4.E15); max Fx0 - SVx = Dx (C_x > 1).

    Tolerances as in the lateral test.
    """
    mf, p = tyre
    fz = load * p["FNOMIN"]
    shx, svx, kxk, dx = _longitudinal_factors(p, fz)
    k0 = -shx
    assert mf.fx0(fz, k0) == pytest.approx(svx, rel=1e-9, abs=1e-9)
    h = 1e-7
    slope = (mf.fx0(fz, k0 + h) - mf.fx0(fz, k0 - h)) / (2 * h)
    assert slope == pytest.approx(kxk, rel=1e-6)
    res = minimize_scalar(
        lambda k: -(mf.fx0(fz, k) - svx), bounds=(k0, k0 + 1.0), method="bounded", options={"xatol": 1e-12}
    )
    assert -res.fun == pytest.approx(dx, rel=1e-9)


def test_iso_w_signs(tyre):
    """ISO-W (TYDEX W) signs as asserted by MFeval_julia test/test_phase4.jl: Fy(+alpha) < 0,
    Fx(+kappa) > 0, Fx(-kappa) < 0; and a positive aligning moment for a positive small alpha
    (the trail lies behind the contact centre)."""
    mf, p = tyre
    fz = p["FNOMIN"]
    assert mf.forces(fz, 0.0, 0.1).fy < 0 < mf.forces(fz, 0.0, -0.1).fy
    assert mf.forces(fz, 0.1, 0.0).fx > 0 > mf.forces(fz, -0.1, 0.0).fx
    assert mf.forces(fz, 0.0, 0.05).mz > 0 > mf.forces(fz, 0.0, -0.05).mz


def test_combined_reduces_to_pure(tyre):
    """G_xa(alpha=0) = 1 and G_yk(kappa=0) = 1, SV_yk(kappa=0) = 0 (4.E51-4.E67): the combined
    forces equal the pure ones on the axes, to round-off."""
    mf, p = tyre
    fz = p["FNOMIN"]
    alpha = np.linspace(-0.4, 0.4, 41)
    kappa = np.linspace(-0.4, 0.4, 41)
    np.testing.assert_allclose(mf.forces(fz, 0.0, alpha).fy, mf.fy0(fz, alpha), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(mf.forces(fz, kappa, 0.0).fx, mf.fx0(fz, kappa), rtol=1e-12, atol=1e-9)


def test_combined_slip_reduces_force(tyre):
    """Combined slip: the side force at alpha = 0.1 rad falls as |kappa| grows to 0.3 and the
    longitudinal force at kappa = 0.1 falls as |alpha| grows (the friction-ellipse effect the
    weighting functions are fitted for)."""
    mf, p = tyre
    fz = p["FNOMIN"]
    kappas = np.array([0.0, 0.1, 0.2, 0.3])
    fy = np.abs(mf.forces(fz, kappas, 0.1).fy)
    assert np.all(np.diff(fy) < 0)
    alphas = np.array([0.0, 0.1, 0.2, 0.3])
    fx = np.abs(mf.forces(fz, 0.1, alphas).fx)
    assert np.all(np.diff(fx) < 0)


def test_mz_at_zero_trail_slip_mf61():
    """MF 6.1 aligning moment at alpha_t = 0 (alpha = -SHt), zero camber, kappa = 0, SSZ = 0:
    the trail is its peak Dt cos(alpha) (A60, 4.E33) and Mz = -Dt cos(alpha) Fy0
    + Dr cos(atan(Br alpha_r)) with Dr = Fz R0 (QDZ6 + QDZ7 dfz) cos(alpha) (4.E47),
    Br = QBZ9 + QBZ10 By Cy (4.E45), alpha_r = alpha + SHy + SVy/Kya (4.E37-38),
    By = Kya / (Cy Dy) (4.E26). Tolerance 1e-9 relative (round-off)."""
    tir = read_tir(DATA / FILES["6.1"])
    mf, p = MagicFormula(tir), tir.parameters()
    fz = 1.2 * p["FNOMIN"]
    fz0 = p["FNOMIN"]
    dfz = (fz - fz0) / fz0
    alpha = -(p["QHZ1"] + p["QHZ2"] * dfz)
    shy, svy, kya, dy = _lateral_factors(p, fz, "6.1")
    dt = (p["QDZ1"] + p["QDZ2"] * dfz) * fz * p["UNLOADED_RADIUS"] / fz0
    cy = p["PCY1"]
    by = kya / (cy * dy)
    br = p["QBZ9"] + p["QBZ10"] * by * cy
    alpha_r = alpha + shy + svy / kya
    dr = fz * p["UNLOADED_RADIUS"] * (p["QDZ6"] + p["QDZ7"] * dfz) * np.cos(alpha)
    expected = -dt * np.cos(alpha) * mf.fy0(fz, alpha) + dr * np.cos(np.arctan(br * alpha_r))
    assert mf.forces(fz, 0.0, alpha).mz == pytest.approx(expected, rel=1e-9)


def test_mf62_file_uses_mf61_equations():
    """The 6.2 file differs from the 6.1 file only in vertical-stiffness and enveloping keywords
    (diff of the two files) and FITTYP; its forces are the 6.1 forces."""
    mf61 = MagicFormula(read_tir(DATA / FILES["6.1"]))
    mf62 = MagicFormula(read_tir(DATA / FILES["6.2"]))
    args = (
        np.array([3000.0, 6752.0, 9000.0]),
        np.array([-0.1, 0.05, 0.2]),
        np.array([0.1, -0.05, 0.2]),
        0.02,
    )
    a, b = mf61.forces(*args), mf62.forces(*args)
    np.testing.assert_array_equal(a.fx, b.fx)
    np.testing.assert_array_equal(a.fy, b.fy)
    np.testing.assert_array_equal(a.mz, b.mz)


def test_pressure_raises_cornering_stiffness_mf61():
    """Kya carries (1 + PPY1 dpi) and sin(PKY4 atan(Fz/(PKY2 (1 + PPY2 dpi) Fz0))) (4.E25):
    checked at dpi = +0.1 against the formula, 1e-12 relative."""
    tir = read_tir(DATA / FILES["6.1"])
    mf, p = MagicFormula(tir), tir.parameters()
    fz, pres = p["FNOMIN"], 1.1 * p["NOMPRES"]
    dpi = 0.1
    expected = (
        p["PKY1"]
        * fz
        * (1 + p["PPY1"] * dpi)
        * np.sin(p["PKY4"] * np.arctan(1.0 / (p["PKY2"] * (1 + p["PPY2"] * dpi))))
    )
    assert mf.forces(fz, 0.0, 0.0, pressure=pres).kya == pytest.approx(expected, rel=1e-12)


def test_camber_shifts_the_lateral_curve(tyre):
    """A camber angle gives a side force at zero slip (camber thrust) and the curve is not odd any
    more: Fy(0, gamma) != Fy(0, 0)."""
    mf, p = tyre
    fz = p["FNOMIN"]
    assert abs(mf.forces(fz, 0.0, 0.0, gamma=0.05).fy - mf.forces(fz, 0.0, 0.0).fy) > 10.0


def test_bad_input():
    mf = MagicFormula(read_tir(DATA / FILES["6.1"]))
    with pytest.raises(InputError, match="fz must be >= 0"):
        mf.forces(-1.0, 0.0, 0.0)
    with pytest.raises(InputError, match="alpha has non-finite"):
        mf.forces(1000.0, 0.0, np.nan)


def test_zero_load_gives_zero_force():
    """A lifted tyre (Fz = 0) carries no force."""
    mf = MagicFormula(read_tir(DATA / FILES["6.1"]))
    r = mf.forces(0.0, 0.1, 0.1)
    assert abs(r.fx) < 1e-6 and abs(r.fy) < 1e-6 and abs(r.mz) < 1e-6


def test_mirrored_side():
    """The MF 6.1 file was measured on the RIGHT (TYRESIDE); on the left it is the mirror image
    (y -> -y): Fy_left(alpha, gamma) = -Fy_right(-alpha, -gamma), Mz likewise, Fx unchanged with
    the mirrored slips. Exact (the same arithmetic)."""
    tir = read_tir(DATA / FILES["6.1"])
    right, left = MagicFormula(tir), MagicFormula(tir, side="left")
    assert right.measured_side == "RIGHT" and left.side == "LEFT"
    alpha, kappa, gamma = np.array([-0.2, 0.03, 0.15]), np.array([0.05, -0.1, 0.0]), 0.03
    a, b = left.forces(6000.0, kappa, alpha, gamma), right.forces(6000.0, kappa, -alpha, -gamma)
    np.testing.assert_array_equal(a.fy, -b.fy)
    np.testing.assert_array_equal(a.mz, -b.mz)
    np.testing.assert_array_equal(a.fx, b.fx)
    np.testing.assert_array_equal(left.fy0(6000.0, alpha, gamma), -right.fy0(6000.0, -alpha, -gamma))
    with pytest.raises(InputError, match="side"):
        MagicFormula(tir, side="middle")


def test_validity_limits():
    """limits='clamp' evaluates at the file's range ends (MF 6.1 file: ALPMAX = 0.96 rad,
    FZMAX = 18000 N); limits='raise' names the input, sample and range."""
    mf = MagicFormula(read_tir(DATA / FILES["6.1"]))
    assert mf.limits["ALPMAX"] == 0.96 and mf.limits["FZMAX"] == 18000.0
    clamped = mf.forces(20000.0, 0.0, 1.2, limits="clamp")
    at_end = mf.forces(18000.0, 0.0, 0.96)
    assert clamped.fy == at_end.fy and clamped.mz == at_end.mz
    with pytest.raises(
        InputError, match=r"alpha = 1\.2 at sample 1 outside .*ALPMIN\.\.ALPMAX = -0\.96\.\.0\.96"
    ):
        mf.forces(6000.0, 0.0, np.array([0.1, 1.2]), limits="raise")
    with pytest.raises(InputError, match="limits"):
        mf.forces(6000.0, 0.0, 0.1, limits="sometimes")


@settings(max_examples=60, deadline=None)
@given(
    load=st.floats(0.05, 2.5),
    alpha=st.floats(-1.0, 1.0),
    kappa=st.floats(-1.0, 1.0),
    which=st.sampled_from(list(FILES)),
)
def test_pure_forces_bounded_by_peak(load, alpha, kappa, which):
    """|Fy0 - SVy| <= |Dy| and |Fx0 - SVx| <= Dx for any slip (|sin| <= 1 in 4.E9 / 4.E19), with
    D and SV from the published factor equations at zero camber (1e-9 relative slack)."""
    tir = read_tir(DATA / FILES[which])
    mf, p = MagicFormula(tir), tir.parameters()
    fz = load * p["FNOMIN"]
    _, svy, _, dy = _lateral_factors(p, fz, mf.version)
    _, svx, _, dx = _longitudinal_factors(p, fz)
    assert abs(float(mf.fy0(fz, alpha)) - svy) <= abs(dy) * (1 + 1e-9)
    assert abs(float(mf.fx0(fz, kappa)) - svx) <= abs(dx) * (1 + 1e-9)


def test_linear_tyre_stiffnesses(tyre):
    """cornering_stiffness = -Kya and slip_stiffness = Kxk (4.E25, 4.E15, written out in the test)
    for the linear single-track models; 1e-12 relative."""
    mf, p = tyre
    fz = 0.8 * p["FNOMIN"]
    _, _, kya, _ = _lateral_factors(p, fz, mf.version)
    _, _, kxk, _ = _longitudinal_factors(p, fz)
    assert mf.cornering_stiffness(fz) == pytest.approx(-kya, rel=1e-12)
    assert mf.cornering_stiffness(fz) > 0.0
    assert mf.slip_stiffness(fz) == pytest.approx(kxk, rel=1e-12)


def _lateral_factors_camber(p, fz, gamma, version):
    """SH_y, SV_y, K_ya, D_y with camber: MF 6.1 4.E23, 4.E25, 4.E27-4.E30 at nominal pressure;
    MF 5.2 manual: PHY3 gamma in SH_y, (PVY3 + PVY4 dfz) gamma in SV_y, (1 - PKY3 |gamma|) in
    K_ya, (1 - PDY3 gamma^2) in mu_y. The default evaluation takes gamma* = gamma (MFeval's
    "revoke alpha_star" mode)."""
    fz0 = p["FNOMIN"]
    dfz = (fz - fz0) / fz0
    if version == "5.2":
        kya = p["PKY1"] * fz0 * np.sin(2 * np.arctan(fz / (p["PKY2"] * fz0))) * (1 - p["PKY3"] * abs(gamma))
        shy = p["PHY1"] + p["PHY2"] * dfz + p["PHY3"] * gamma
        svy = fz * (p["PVY1"] + p["PVY2"] * dfz + (p["PVY3"] + p["PVY4"] * dfz) * gamma)
        dy = (p["PDY1"] + p["PDY2"] * dfz) * (1 - p["PDY3"] * gamma**2) * fz
        return shy, svy, kya, dy
    g = gamma
    kya = (
        p["PKY1"]
        * fz0
        * (1 - p["PKY3"] * abs(g))
        * np.sin(p["PKY4"] * np.arctan(fz / ((p["PKY2"] + p["PKY5"] * g**2) * fz0)))
    )
    kyg0 = fz * (p["PKY6"] + p["PKY7"] * dfz)
    svyg = fz * (p["PVY3"] + p["PVY4"] * dfz) * g
    shy = p["PHY1"] + p["PHY2"] * dfz + (kyg0 * g - svyg) / kya
    svy = fz * (p["PVY1"] + p["PVY2"] * dfz) + svyg
    dy = (p["PDY1"] + p["PDY2"] * dfz) * (1 - p["PDY3"] * g**2) * fz
    return shy, svy, kya, dy


@pytest.mark.parametrize("gamma", [-0.06, 0.04])
def test_pure_lateral_with_camber(tyre, gamma):
    """With camber the curve still passes through SV_y at -SH_y with slope K_ya and peaks at D_y:
    exercises the camber terms (PKY3, PKY5, PKY6, PKY7, PVY3, PVY4, PDY3, PHY3). Tolerances as
    in the zero-camber test."""
    mf, p = tyre
    fz = 1.1 * p["FNOMIN"]
    shy, svy, kya, dy = _lateral_factors_camber(p, fz, gamma, mf.version)
    a0 = -shy
    assert mf.fy0(fz, a0, gamma) == pytest.approx(svy, rel=1e-9, abs=1e-9)
    h = 1e-6
    slope = (mf.fy0(fz, a0 + h, gamma) - mf.fy0(fz, a0 - h, gamma)) / (2 * h)
    assert slope == pytest.approx(kya, rel=1e-6)
    res = minimize_scalar(
        lambda a: -np.sign(kya) * (mf.fy0(fz, a, gamma) - svy),
        bounds=(a0, a0 + 1.2),
        method="bounded",
        options={"xatol": 1e-10},
    )
    assert -res.fun == pytest.approx(abs(dy), rel=1e-9)


def test_clamped_low_load_scales_to_zero():
    """MF 5.2 file: FZMIN = 100 N. Clamped, a load below FZMIN is evaluated at FZMIN and scaled
    by Fz / FZMIN: zero for a lifted tyre, half at 50 N (exact)."""
    mf = MagicFormula(read_tir(DATA / FILES["5.2"]))
    assert mf.limits["FZMIN"] == 100.0
    at_min = mf.forces(100.0, 0.05, 0.1, limits="clamp")
    half = mf.forces(50.0, 0.05, 0.1, limits="clamp")
    lifted = mf.forces(0.0, 0.05, 0.1, limits="clamp")
    assert half.fy == pytest.approx(0.5 * at_min.fy, rel=1e-14) and half.fx == pytest.approx(
        0.5 * at_min.fx, rel=1e-14
    )
    assert lifted.fx == 0.0 and lifted.fy == 0.0 and lifted.mz == 0.0


def _scaled(text: str, **factors: float) -> str:
    out = []
    for line in text.splitlines():
        key = line.split("=", 1)[0].strip().upper()
        out.append(f"{key} = {factors[key]}" if key in factors else line)
    return "\n".join(out)


def test_scaling_factors_enter_as_in_mfeval():
    """The user scaling factors enter as in MFeval (Solver.calculateFx0/Fy0, with A_mu = 1 in
    4.E8 so LMU' = LMU): the peak D and the vertical shift SV scale with LMUX / LMUY, the slip
    stiffnesses with LKX / LKY, the horizontal shifts with LHX / LHY (MF 6.1 file, zero camber,
    nominal pressure; 1e-12 relative)."""
    text = (DATA / FILES["6.1"]).read_text()
    base = MagicFormula(read_tir(DATA / FILES["6.1"]))
    f = {"LMUX": 0.8, "LMUY": 0.7, "LKX": 1.3, "LKY": 0.9, "LHX": 2.0, "LHY": 1.5, "LVX": 1.0, "LVY": 1.0}
    mf = MagicFormula(parse_tir(_scaled(text, **f), "scaled"))
    p = base._p
    fz = 1.2 * p["FNOMIN"]
    shy, svy, kya, dy = _lateral_factors(p, fz, "6.1")
    shx, svx, kxk, dx = _longitudinal_factors(p, fz)
    r = mf.forces(fz, 0.0, 0.0)
    assert r.kya == pytest.approx(f["LKY"] * kya, rel=1e-12)
    assert r.kxk == pytest.approx(f["LKX"] * kxk, rel=1e-12)
    assert r.muy * fz == pytest.approx(f["LMUY"] * dy, rel=1e-12)
    assert r.mux * fz == pytest.approx(f["LMUX"] * dx, rel=1e-12)
    assert mf.fy0(fz, -f["LHY"] * shy) == pytest.approx(f["LMUY"] * svy, rel=1e-12)
    assert mf.fx0(fz, -f["LHX"] * shx) == pytest.approx(f["LMUX"] * svx, rel=1e-12)
