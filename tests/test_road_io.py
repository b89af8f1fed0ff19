"""Profile readers: x-z text/CSV, ERD and OpenCRG (pycrg, the [crg] extra).

The ERD and CRG files are written here by hand in the documented layouts (UMTRI ERD header
with line-2 fields and an END line; OpenCRG ASCII "LRFI": $CT / $ROAD_CRG / $KD_DEFINITION
blocks, then 10-character fields, 8 per record).
"""

from pathlib import Path

import numpy as np
import pytest

from roadload import road
from roadload.errors import FileFormatError, InputError, UnitError
from roadload.road._io import read_crg, read_erd, read_profile, read_xz, write_xz

DATA = Path(__file__).parent / "data" / "iri"


def test_reads_the_measured_profile():
    """michalsorel/iri profile_1.txt: 2177 points, 478.0-1022.0 m at 0.25 m (SOURCES.md)."""
    prof = read_profile(DATA / "profile_1.txt")
    assert prof.n_samples == 2177 and prof.dx == pytest.approx(0.25)
    assert prof.x[0] == 478.0 and prof.x[-1] == 1022.0
    assert prof.z_left[0] == pytest.approx(583.1370)


def test_header_units_are_converted(tmp_path):
    path = tmp_path / "p.csv"
    path.write_text("# measured\nx [m], z_left [mm], z_right [mm]\n"
                    "0.0, 1.5, -2\n0.1, 2.5, -3\n0.2, 3.5, -4\n")
    prof = read_xz(path)
    assert prof.two_tracks and prof.z_left[1] == pytest.approx(2.5e-3)
    assert prof.z_right[2] == pytest.approx(-4e-3)
    feet = tmp_path / "p.txt"
    feet.write_text("0 1\n1 2\n2 3\n")
    prof = read_xz(feet, x_unit="ft", z_unit="in")
    assert prof.dx == pytest.approx(0.3048) and prof.z_left[0] == pytest.approx(0.0254)


def test_write_read_round_trip(tmp_path):
    prof = road.iso8608("C", length=20.0, dx=0.1, seed=1, track_width=1.5)
    write_xz(tmp_path / "out.csv", prof)
    back = read_xz(tmp_path / "out.csv")
    np.testing.assert_allclose(back.z_left, prof.z_left, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(back.z_right, prof.z_right, rtol=1e-9, atol=1e-15)


def test_irregular_spacing_is_an_error_unless_resampling_is_asked(tmp_path):
    path = tmp_path / "irregular.txt"
    path.write_text("0 0\n0.25 1\n0.5 2\n0.9 3\n1.0 4\n")
    with pytest.raises(FileFormatError, match="irregular spacing at sample 3"):
        read_xz(path)
    prof = read_xz(path, resample=True, resample_to=0.25)
    np.testing.assert_allclose(prof.z_left, [0, 1, 2, 2 + 0.25 / 0.4, 4])


def test_bad_text_files(tmp_path):
    path = tmp_path / "bad.txt"
    path.write_text("0 0\n0.1 x\n")
    with pytest.raises(FileFormatError, match="line 2"):
        read_xz(path)
    path.write_text("0 0 0 0\n")
    with pytest.raises(FileFormatError, match="expected 2 columns"):
        read_xz(path)
    path.write_text("x [m] z [N]\n0 0\n1 1\n")
    with pytest.raises(UnitError, match="not a length"):
        read_xz(path)
    with pytest.raises(FileFormatError, match="cannot read"):
        read_xz(tmp_path / "missing.txt")


def erd_text(n=40, header_points=None, names="Left    Right   ", end=True):
    """A two-channel text ERD file: LTPP-style line 2 (NCHAN, NPTS, ..., DT, FORMAT)."""
    x = 0.25 * np.arange(n)
    left, right = 10 * np.sin(x), -5 * np.cos(x)  # mm
    layout = f"      2, {header_points or n:6d},     -1,      1,      5,       0.2500,     -1,"
    lines = ["ERDFILEV2.00", layout,
             "TITLE   test section", f"SHORTNAM{names}", "UNITSNAMmm      mm      ", "XUNITS  m"]
    if end:
        lines.append("END")
    lines += [f"{a:12.5f}{b:12.5f}" for a, b in zip(left, right, strict=True)]
    return "\n".join(lines) + "\n", x, left, right


def test_reads_an_erd_file(tmp_path):
    text, x, left, right = erd_text()
    path = tmp_path / "section.erd"
    path.write_text(text)
    prof = read_profile(path)
    assert prof.dx == pytest.approx(0.25) and prof.n_samples == 40
    np.testing.assert_allclose(prof.z_left, left * 1e-3, atol=1e-8)
    np.testing.assert_allclose(prof.z_right, right * 1e-3, atol=1e-8)
    swapped = read_erd(path, tracks=("Right",), x0=100.0)
    assert not swapped.two_tracks and swapped.x[0] == 100.0
    np.testing.assert_allclose(swapped.z_left, right * 1e-3, atol=1e-8)


def test_bad_erd_files(tmp_path):
    path = tmp_path / "bad.erd"
    text, *_ = erd_text(header_points=50)
    path.write_text(text)
    with pytest.raises(FileFormatError, match="announces 50 samples"):
        read_erd(path)
    text, *_ = erd_text(end=False)
    path.write_text(text)
    with pytest.raises(FileFormatError, match="no END line"):
        read_erd(path)
    path.write_text("ERDFILEV2.00\n2, 10\nEND\n")
    with pytest.raises(FileFormatError, match="line 2"):
        read_erd(path)
    path.write_text("hello\n1 2\n3 4\n")
    with pytest.raises(FileFormatError, match="not an ERD file"):
        read_erd(path)
    text, *_ = erd_text()
    path.write_text(text)
    with pytest.raises(InputError, match="no profile channel 'Centre'"):
        read_erd(path, tracks=("Centre",))


def crg_text():
    """OpenCRG ASCII (LRFI) road: u 0..10 m step 0.5, long sections at v = -1, 0, 1 m,
    z = 0.01 u + 0.002 v + 0.003 sin(u)."""
    u = 0.5 * np.arange(21)
    v = np.array([-1.0, 0.0, 1.0])
    z = 0.01 * u[:, None] + 0.002 * v[None, :] + 0.003 * np.sin(u)[:, None]
    header = ["$CT", "hand-made test road for roadload", "$",
              "$ROAD_CRG",
              "REFERENCE_LINE_START_U   = 0.0", "REFERENCE_LINE_END_U     = 10.0",
              "REFERENCE_LINE_INCREMENT = 0.5",
              "LONG_SECTION_V_RIGHT     = -1.0", "LONG_SECTION_V_LEFT      = 1.0",
              "LONG_SECTION_V_INCREMENT = 1.0", "$",
              "$KD_DEFINITION", "#:LRFI", "D:long section 1,m", "D:long section 2,m", "D:long section 3,m",
              "$", "$" * 72]
    records = ["".join(f" {value:9.6f}" for value in row) for row in z]
    return "\n".join(header + records) + "\n", u, z


def test_reads_an_opencrg_file(tmp_path):
    """pycrg (ASAM OpenCRG C API) evaluates the grid; on grid points it returns the stored
    values (9 significant characters in LRFI, tolerance 1e-6 m)."""
    text, u, z = crg_text()
    path = tmp_path / "road.crg"
    path.write_text(text)
    centre = read_crg(path)
    np.testing.assert_allclose(centre.x, u)
    np.testing.assert_allclose(centre.z_left, z[:, 1], atol=1e-6)
    both = read_profile(path, v=(1.0, -1.0), du=0.25)
    assert both.two_tracks and both.dx == pytest.approx(0.25)
    np.testing.assert_allclose(both.z_left[::2], z[:, 2], atol=1e-6)
    np.testing.assert_allclose(both.z_right[::2], z[:, 0], atol=1e-6)
    with pytest.raises(InputError, match="outside the road"):
        read_crg(path, v=2.5)
    with pytest.raises(FileFormatError, match="no such OpenCRG file"):
        read_crg(tmp_path / "missing.crg")


def test_missing_pycrg_says_how_to_install(tmp_path, monkeypatch):
    """Without the optional package the reader names the extra to install (roadload.errors.require)."""
    import sys

    from roadload.errors import MissingDependencyError

    text, _, _ = crg_text()
    path = tmp_path / "road.crg"
    path.write_text(text)
    monkeypatch.setitem(sys.modules, "pycrg", None)  # makes 'import pycrg' fail
    with pytest.raises(MissingDependencyError, match=r"roadload\[crg\]"):
        read_crg(path)


def test_erd_fixed_width_format_and_position_channel(tmp_path):
    """Line-2 format (2F7.3): numbers that touch are split by the field width; DT = 0 means the
    first channel is the position."""
    path = tmp_path / "fixed.erd"
    rows = "".join(f"{0.5 * i:7.3f}{-10.0 - i:7.3f}\n" for i in range(30))
    path.write_text("ERDFILEV2.00\n 2, 30, -1, 1, 5, 0.0, (2F7.3)\nSHORTNAMDist    Elev    \n"
                    "UNITSNAMft      in      \nEND\n" + rows)
    assert " 0.000-10.000" in path.read_text()  # the fields do touch
    prof = read_erd(path)
    assert prof.dx == pytest.approx(0.5 * 0.3048)
    np.testing.assert_allclose(prof.z_left, (-10.0 - np.arange(30)) * 0.0254)


def test_opencrg_along_a_driven_path(tmp_path):
    """The hand-made road's reference line starts at x = y = 0 heading +x, so a path along
    y = 0.5 m sees z at v = 0.5 m: 0.01 u + 0.001 + 0.003 sin(u), the grid being bilinear in v
    (exact between long sections for this z, linear in v). Tracks 1 m apart either side of
    y = 0 see v = +0.5 and -0.5 m."""
    text, u, z = crg_text()
    path = tmp_path / "road.crg"
    path.write_text(text)
    line = np.array([[0.0, 0.5], [4.0, 0.5], [10.0, 0.5]])
    prof = read_crg(path, path_xy=line, du=0.5)
    np.testing.assert_allclose(prof.x, u)
    np.testing.assert_allclose(prof.z_left, 0.5 * (z[:, 1] + z[:, 2]), atol=1e-6)
    pair = read_crg(path, path_xy=[[0.0, 0.0], [10.0, 0.0]], du=0.5, track_width=1.0)
    np.testing.assert_allclose(pair.z_left, 0.5 * (z[:, 1] + z[:, 2]), atol=1e-6)
    np.testing.assert_allclose(pair.z_right, 0.5 * (z[:, 0] + z[:, 1]), atol=1e-6)
    with pytest.raises(InputError, match="repeats a point at index 1"):
        read_crg(path, path_xy=[[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
