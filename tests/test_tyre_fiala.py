"""Fiala tyre (Adams/Tire Fiala equations, [Rehnberg2008] section 4.3.1).

Checks against the closed form properties of the model: the slope at zero slip is the given
stiffness, the force saturates at mu Fz with mu interpolated between mu_max and mu_min by the
comprehensive slip, the sliding branch joins the elastic one continuously at the critical slip.
[Rehnberg2008] figure 12 parameters: C_alpha = 600 kN/rad, Fz = 30 kN, mu_max 0.9, mu_min 0.5.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from roadload.errors import FileFormatError, InputError
from roadload.tyre import FialaTyre, VerticalTyre, parse_tir

FIG12 = FialaTyre(cornering_stiffness=600e3, longitudinal_stiffness=900e3, mu_max=0.9, mu_min=0.5, width=0.6)
FZ = 30e3


def test_slope_at_zero_slip_equals_stiffness():
    """dFy/dalpha(0) = -C_alpha and dFx/dkappa(0) = C_kappa; central differences with h = 1e-7
    (elastic branch: the error is h^2 times the third derivative, far below 1e-6 relative)."""
    h = 1e-7
    dfy = (FIG12.forces(FZ, 0.0, h).fy - FIG12.forces(FZ, 0.0, -h).fy) / (2 * h)
    dfx = (FIG12.forces(FZ, h, 0.0).fx - FIG12.forces(FZ, -h, 0.0).fx) / (2 * h)
    assert dfy == pytest.approx(-600e3, rel=1e-6)
    assert dfx == pytest.approx(900e3, rel=1e-6)


def test_saturation_equals_mu_fz():
    """Full sliding (comprehensive slip >= 1, tan(alpha) >= 1): |Fy| = mu_min Fz exactly; beyond
    the critical angle atan(3 mu Fz / C_alpha) with mu from the interpolation |Fy| = mu Fz."""
    assert FIG12.forces(FZ, 0.0, np.radians(50.0)).fy == pytest.approx(-0.5 * FZ, rel=1e-12)
    alpha = np.radians(30.0)
    mu = 0.9 - 0.4 * np.tan(alpha)
    assert np.arctan(3 * mu * FZ / 600e3) < alpha  # sliding
    assert FIG12.forces(FZ, 0.0, alpha).fy == pytest.approx(-mu * FZ, rel=1e-12)
    assert FIG12.forces(FZ, 0.0, -alpha).fy == pytest.approx(mu * FZ, rel=1e-12)


def test_longitudinal_sliding_branch():
    """Sliding Fx = mu Fz - (mu Fz)^2 / (4 kappa C_kappa); continuous at kappa_c = mu Fz/(2 C_kappa)
    where both branches give mu Fz / 2 (with mu evaluated at that slip)."""
    kappa = 0.5
    mu = 0.9 - 0.4 * kappa
    expected = mu * FZ - (mu * FZ) ** 2 / (4 * kappa * 900e3)
    assert FIG12.forces(FZ, kappa, 0.0).fx == pytest.approx(expected, rel=1e-12)
    assert FIG12.forces(FZ, -kappa, 0.0).fx == pytest.approx(-expected, rel=1e-12)
    # continuity across the critical slip: solve kappa_c = mu(kappa_c) Fz / (2 C)
    c = 900e3
    kc = 0.9 * FZ / (2 * c + 0.4 * FZ)
    below, above = FIG12.forces(FZ, kc * (1 - 1e-9), 0.0).fx, FIG12.forces(FZ, kc * (1 + 1e-9), 0.0).fx
    assert below == pytest.approx(above, rel=1e-6)


@settings(max_examples=60, deadline=None)
@given(alpha=st.floats(-1.3, 1.3), kappa=st.floats(-1.0, 1.0), fz=st.floats(0.0, 1e5))
def test_force_never_exceeds_friction(alpha, kappa, fz):
    """|Fy| <= mu Fz and |Fx| <= mu Fz for any slip; Fy is odd in alpha."""
    r = FIG12.forces(fz, kappa, alpha)
    assert abs(r.fy) <= r.mu * fz * (1 + 1e-12) + 1e-9
    assert abs(r.fx) <= r.mu * fz * (1 + 1e-12) + 1e-9
    assert FIG12.forces(fz, kappa, -alpha).fy == pytest.approx(-r.fy, abs=1e-9)


def test_aligning_moment_vanishes_at_zero_and_in_sliding():
    """Mz = 2 mu Fz w (1 - H) H^3: zero at alpha = 0 (H = 1) and at the critical angle (H = 0)."""
    assert FIG12.forces(FZ, 0.0, 0.0).mz == 0.0
    assert FIG12.forces(FZ, 0.0, np.radians(40.0)).mz == 0.0
    assert FIG12.forces(FZ, 0.0, np.radians(2.0)).mz > 0.0


def test_invalid_parameters():
    with pytest.raises(InputError, match="mu_min"):
        FialaTyre(600e3, 900e3, mu_max=0.5, mu_min=0.9)
    with pytest.raises(InputError, match="cornering_stiffness"):
        FialaTyre(-1.0, 900e3, 0.9, 0.5)
    with pytest.raises(InputError, match="fz"):
        FIG12.forces(-1.0, 0.0, 0.0)


_FIALA_TIR = """[MDI_HEADER]
FILE_TYPE = 'tir'
[UNITS]
LENGTH = 'mm'
FORCE = 'newton'
ANGLE = 'degree'
MASS = 'kg'
TIME = 'second'
[MODEL]
PROPERTY_FILE_FORMAT = 'FIALA'
[DIMENSION]
UNLOADED_RADIUS = 322.0
WIDTH = 235.0
[PARAMETER]
VERTICAL_STIFFNESS = 310.0   $ N/mm
VERTICAL_DAMPING = 3.1       $ N s/mm
ROLLING_RESISTANCE = 0.02    $ mm
CSLIP = 1000.0
CALPHA = 800.0               $ N/deg
UMIN = 0.9
UMAX = 1.0
"""


def test_from_adams_fiala_file_in_mm_and_degrees():
    """An Adams/Tire Fiala property file in mm and degrees (keywords as in Adams: CSLIP, CALPHA,
    UMIN, UMAX, ROLLING_RESISTANCE, VERTICAL_STIFFNESS): CALPHA 800 N/deg = 800 * 180/pi N/rad,
    stiffness 310 N/mm = 310 kN/m, damping 3.1 N s/mm = 3100 N s/m, width 0.235 m, radius
    0.322 m, rolling resistance arm 0.02 mm = 2e-5 m (My = -6e-2 N m at 3 kN). Exact up to the
    unit factors (1e-12)."""
    tir = parse_tir(_FIALA_TIR, source="fiala.tir")
    assert tir.model == "FIALA"
    tyre = FialaTyre.from_tir(tir)
    assert tyre.cornering_stiffness == pytest.approx(800.0 * 180.0 / np.pi, rel=1e-12)
    assert tyre.longitudinal_stiffness == 1000.0 and tyre.mu_max == 1.0 and tyre.mu_min == 0.9
    assert tyre.width == pytest.approx(0.235, rel=1e-12)
    assert tyre.forces(3000.0, 0.0, 0.0).my == pytest.approx(-0.06, rel=1e-12)
    vertical = VerticalTyre.from_tir(tir)
    assert vertical.stiffness == pytest.approx(310e3, rel=1e-12)
    assert vertical.damping == pytest.approx(3100.0, rel=1e-12)
    assert vertical.unloaded_radius == pytest.approx(0.322, rel=1e-12)


def test_fiala_file_errors():
    with pytest.raises(FileFormatError, match=r"fiala\.tir: keyword CALPHA is missing in \[PARAMETER\]"):
        parse_tir(_FIALA_TIR.replace("CALPHA = 800.0", ""), source="fiala.tir")
    with pytest.raises(FileFormatError, match=r"fiala\.tir: .*mu_min"):
        FialaTyre.from_tir(parse_tir(_FIALA_TIR.replace("UMIN = 0.9", "UMIN = 1.2"), source="fiala.tir"))
    with pytest.raises(FileFormatError, match="ANGLE = 'grad' is unknown"):
        parse_tir(_FIALA_TIR.replace("'degree'", "'grad'"), source="fiala.tir")
