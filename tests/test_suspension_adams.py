"""Adams/Car subsystem hardpoint tables: units, frame and symmetry conversion, round trip.

Outside reference: the TeimOrbit layout of an Adams/Car ``.sub`` file (``[UNITS]`` block and a
``[HARDPOINT]`` table ``{hardpoint_name symmetry x_value y_value z_value}``) and Adams/Car's
vehicle frame (x rearward, y right, z up) against ISO 8855 (x forward, y left, z up). The bundled
double wishbone is written in that frame (in mm, left side at negative y) and must come back as
the same corner with the same K&C curves.
"""

from pathlib import Path

import numpy as np
import pytest

from roadload import suspension
from roadload._io import tomllib  # tomli on Python 3.10
from roadload.errors import FileFormatError
from roadload.suspension._adams import hardpoints_table, read_adams_hardpoints

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "models"

MODEL = str(EXAMPLES / "front_double_wishbone.toml")


def _sub_file(path, hardpoints, unit="mm", scale=1e3):
    rows = ["$---------------------------------------------------------------------MDI_HEADER",
            "[MDI_HEADER]", " FILE_TYPE  =  'sub'", "$--------------------------------------------UNITS",
            "[UNITS]", f" LENGTH  =  '{unit}'", " ANGLE  =  'degrees'",
            "$----------------------------------------------------------------------HARDPOINT",
            "[HARDPOINT]", "{hardpoint_name                  symmetry         x_value    y_value    z_value}"]
    for name, (x, y, z) in hardpoints.items():
        rows.append(f" '{name:<28}'  'left/right'  {-x * scale:12.4f} {-y * scale:12.4f} {z * scale:12.4f}")
    rows.append(" 'path_error_reference        '  'single    '        0.0         0.0         0.0")
    rows += ["$----------------------------------------------------------------SOLVER_SETTINGS",
             "[SOLVER_SETTINGS]", " INTEGRATOR          =  'gstiff'"]
    path.write_text("\n".join(rows) + "\n")


@pytest.mark.parametrize(("unit", "scale"), [("mm", 1e3), ("meter", 1.0)])
def test_round_trip_through_an_adams_subsystem_gives_the_same_corner(tmp_path, unit, scale):
    susp = suspension.load(MODEL)
    sub = tmp_path / "front.sub"
    _sub_file(sub, susp.hardpoints, unit, scale)
    read = read_adams_hardpoints(sub)
    for name, point in susp.hardpoints.items():
        np.testing.assert_allclose(read[name], point, atol=1e-7)  # 4 decimals of the file
    np.testing.assert_allclose(read["path_error_reference"], 0.0)
    with open(MODEL, encoding="utf-8") as handle:
        raw = tomllib.loads(handle.read())
    raw["hardpoints"] = tomllib.loads(hardpoints_table(read, names=susp.hardpoints))["hardpoints"]
    again = suspension.from_dict(raw)
    travel = np.linspace(-0.05, 0.05, 5)
    np.testing.assert_allclose(suspension.kinematics(again, travel)["camber"],
                               suspension.kinematics(susp, travel)["camber"], atol=1e-6)


def test_bad_rows_and_units_name_the_line(tmp_path):
    sub = tmp_path / "bad.sub"
    sub.write_text("[UNITS]\n LENGTH = 'mm'\n[HARDPOINT]\n{hardpoint_name symmetry x y z}\n"
                   " 'a' 'single' 1.0 2.0\n")
    with pytest.raises(FileFormatError, match="line 5"):
        read_adams_hardpoints(sub)
    sub.write_text("[UNITS]\n LENGTH = 'furlong'\n[HARDPOINT]\n 'a' 'single' 1 2 3\n")
    with pytest.raises(FileFormatError, match="line 2.*furlong"):
        read_adams_hardpoints(sub)
    sub.write_text("[UNITS]\n LENGTH = 'mm'\n")
    with pytest.raises(FileFormatError, match="no \\[HARDPOINT\\]"):
        read_adams_hardpoints(sub)
