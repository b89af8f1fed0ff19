"""The Python scripts of examples/ run, and say what they claim.

examples/tour.py is the README's one-screen tour (its code lines are the README's); examples/quarter_car_student.py
is user story 6, checked here against closed forms: the step response's final value is the step height (final-value
theorem: a quarter car on a raised road comes to rest on it), and the mode frequencies are those of
``QuarterCar.eigen`` (the eigenvalues of A).
"""

from __future__ import annotations

import re
import runpy
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def _code_lines(text: str) -> list[str]:
    lines = []
    for line in text.splitlines():
        code = line.split("#", 1)[0].rstrip() if not line.lstrip().startswith("#") else ""
        if code.strip() and not code.startswith(("import os", "from pathlib", "os.chdir")):
            lines.append(code.strip())
    return lines


def test_tour_is_the_readmes_tour():
    readme = (ROOT / "README.md").read_text()
    tour = re.findall(r"```python\n(.*?)```", readme, flags=re.S)[0]
    script = (EXAMPLES / "tour.py").read_text().split("# --- the tour", 1)[1].split("\n", 1)[1]
    assert _code_lines(script) == _code_lines(tour)


def test_tour_runs(capsys, monkeypatch):
    monkeypatch.setattr(sys, "argv", ["tour.py"])
    monkeypatch.chdir(ROOT)
    runpy.run_path(str(EXAMPLES / "tour.py"), run_name="__main__")
    out = capsys.readouterr().out
    assert "IRI" in out and "a_w" in out and "class C" in out


def test_quarter_car_student(tmp_path):
    sys.path.insert(0, str(EXAMPLES))
    try:
        student = runpy.run_path(str(EXAMPLES / "quarter_car_student.py"))
    finally:
        sys.path.remove(str(EXAMPLES))
    figures = student["main"](tmp_path)
    assert (tmp_path / "quarter_car_student.png").stat().st_size > 10_000
    # final value theorem: 1e-3 of the step, the body mode (zeta 0.33 at 1.24 Hz) has decayed to ~5e-4 in 3 s
    assert figures["step_final"] == pytest.approx(0.05, rel=1e-3)
    assert figures["step_peak"] > 0.05  # an underdamped body overshoots
    from roadload import vehicle

    body, wheel = vehicle.QuarterCar.passenger_car().eigen()
    assert figures["body_frequency"] == body.natural_frequency
    assert figures["wheel_frequency"] == wheel.natural_frequency
    # the textbook trade-off: least body acceleration needs less damping than least dynamic tyre load
    assert figures["comfort_damper"] < figures["road_holding_damper"]
