"""Fuzzing the job and model files: every outcome is a result or one roadload error, never a traceback.

Each example starts from a bundled example file (the jobs, the suspension models, the wheel loader),
applies one to three mutations (a key deleted, renamed or added; a value replaced by another type or an
out-of-range number: NaN, inf, zero, negative, huge; a table replaced by a scalar; a character of the
text changed) and reads the file the way the command line does. The property: the reader returns, or
raises a :class:`roadload.errors.RoadloadError`; any other exception is a bug (it would reach the user
as a traceback). The loading paths are fuzzed fully (file reading, schema, model building, the rank
check); a few examples run end to end through ``roadload.cli.main``, where the outcome must be exit 0 or
exit 2 with one line on stderr. Crashes found by this test are kept as explicit examples below.
"""

from __future__ import annotations

import json
import math
import os
import shutil
from pathlib import Path

import pytest
import tomllib
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from roadload import jobs, suspension
from roadload.cli import main
from roadload.errors import RoadloadError
from roadload.models.wheel_loader import build_wheel_loader, load_wheel_loader

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
JOBS = ("quarter_car_road.toml", "belgian_block_loads.toml", "belgian_block_wheel_center.toml")
MODELS = ("front_double_wishbone.toml", "front_double_wishbone_bushings.toml", "front_macpherson.toml",
          "rear_five_link.toml")


# --- a small TOML writer (the standard library reads TOML, it does not write it) ---------------------

def _key(k: str) -> str:
    return _string(k)


def _string(s: str) -> str:
    return json.dumps(s, ensure_ascii=False).replace("\x7f", "\\u007f")


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def dumps(table: dict, prefix: tuple[str, ...] = ()) -> str:
    """TOML text of a nested table (scalars first, then sub-tables as [a.b] headers)."""
    lines = [f"{_key(k)} = {_value(v)}" for k, v in table.items() if not isinstance(v, dict)]
    for k, v in table.items():
        if isinstance(v, dict):
            path = (*prefix, k)
            lines.append(f"\n[{'.'.join(_key(p) for p in path)}]")
            lines.append(dumps(v, path))
    return "\n".join(lines)


# --- mutations ----------------------------------------------------------------------------------------

def _paths(table: dict, prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    out = []
    for k, v in table.items():
        out.append((*prefix, k))
        if isinstance(v, dict):
            out.extend(_paths(v, (*prefix, k)))
    return out


def _parent(table: dict, path: tuple[str, ...]) -> dict:
    for k in path[:-1]:
        table = table[k]
    return table


SCALARS = st.one_of(
    st.booleans(),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.sampled_from([0, -1, 1, 2, 0.0, -0.0, -1.0, 1e-300, 1e300, 5e-324, math.nan, math.inf, -math.inf]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.sampled_from(["", "mm", "deg", "left", "right", "C", "z", "acc_z", "models/front_macpherson.toml",
                     "road", "measurement", "quarter_car", "suspension", "../..", "/", "data"]),
)
VALUES = st.one_of(
    SCALARS,
    st.lists(SCALARS, max_size=4),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=2, max_size=7),
    st.dictionaries(st.sampled_from(["x", "y", "z", "a", "kind"]), SCALARS, max_size=3),
)
NAMES = st.one_of(st.text(min_size=1, max_size=10),
                  st.sampled_from(["kind", "file", "rate", "x", "z", "stifness", "mass", "lca_outer",
                                   "bandpass", "channels", "name", "template", "unit"]))


@st.composite
def mutated(draw, base: dict) -> dict:
    """``base`` with one to three mutations (a deep copy: the base is never changed)."""
    table = json.loads(json.dumps(base))  # deep copy; TOML values are JSON values (nan/inf included)
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(table)
        # "scale" and "copy" keep the type, so they get past the schema to the models: a number made
        # negative, zero, tiny or huge; a hardpoint put onto another one (degenerate geometry)
        op = draw(st.sampled_from(["delete", "rename", "value", "add", "scale", "scale", "copy", "copy"]
                                  if paths else ["add"]))
        if op == "add":
            tables = [p for p in paths if isinstance(_parent(table, p)[p[-1]], dict)]
            where = table
            if tables and draw(st.booleans()):
                path = draw(st.sampled_from(tables))
                where = _parent(table, path)[path[-1]]
            where[draw(NAMES)] = draw(VALUES)
            continue
        path = draw(st.sampled_from(paths))
        parent, key = _parent(table, path), path[-1]
        if op == "delete":
            del parent[key]
        elif op == "rename":
            parent[draw(NAMES)] = parent.pop(key)
        elif op == "scale" and isinstance(parent[key], (int, float)) and not isinstance(parent[key], bool):
            parent[key] = parent[key] * draw(st.sampled_from([-1, 0, 1e-9, 1e9, 0.5, 2]))
        elif op == "copy" and not isinstance(parent[key], dict):
            alike = [k for k, v in parent.items() if k != key and type(v) is type(parent[key])
                     and (not isinstance(v, list) or len(v) == len(parent[key]))]
            if alike:
                parent[key] = json.loads(json.dumps(parent[draw(st.sampled_from(sorted(alike)))]))
                if isinstance(parent[key], list) and parent[key] and draw(st.booleans()):
                    # near, not on, the other point: 1e-9 of a unit off (a nearly singular linkage)
                    parent[key] = [x + 1e-9 if isinstance(x, float) else x for x in parent[key]]
        else:
            parent[key] = draw(VALUES)
    return table


@st.composite
def mutated_text(draw, text: str) -> str:
    """The raw text with a character deleted, replaced or inserted (the TOML reader's errors)."""
    i = draw(st.integers(0, len(text)))
    op = draw(st.sampled_from(["delete", "insert", "truncate"]))
    char = draw(st.sampled_from(list("=[]\"'{},.#\n\\\x00é") + ["\ufeff", "[[a]]\n", "x = 1\n"]))
    if op == "delete":
        return text[:i] + text[i + 1:]
    if op == "insert":
        return text[:i] + char + text[i:]
    return text[:i]


# --- what is read, and how -----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    """A copy of examples/ (the jobs' data and model files resolve relative to it)."""
    folder = tmp_path_factory.mktemp("fuzz") / "examples"
    shutil.copytree(EXAMPLES, folder, ignore=shutil.ignore_patterns("studies", "*.py"))
    return folder


def _read_job(path: Path) -> None:
    """What `roadload run` reads before it computes: the job, its model file, the corner built from it."""
    job = jobs.load_job(path)
    model = job.model
    if model is not None and model.kind == "suspension":
        corner = suspension.build(suspension.load(job.resolve(model.file)), model.side)
        assert corner.compiled.m > 0


def _read_model(path: Path) -> None:
    """What `roadload kinematics` does first: load, build (the rank check), and a short sweep."""
    susp = suspension.load(path)
    suspension.build(susp, hold_travel="spring", spring_length=0.3)
    curves = suspension.kinematics(susp, [-0.01, 0.0, 0.01])
    assert len(curves) == 3


def _read_wheel_loader(path: Path) -> None:
    build_wheel_loader(load_wheel_loader(path), suspended=True)


def _read_vehicle(path: Path) -> None:
    """What a vehicle run does first: the vehicle file, its corner and tyre files, the assembled car."""
    from roadload import car
    car.build_vehicle(car.load_vehicle(path))


def _outcome(reader, path: Path) -> None:
    """The property: a result or a roadload error; anything else propagates and fails the test."""
    try:
        reader(path)
    except RoadloadError as exc:
        message = " ".join(str(exc).split())
        assert message, "an error with no words"
        event(f"refused: {type(exc).__name__}")
    else:
        event("accepted")


FILES = ([("job", name) for name in JOBS] + [("model", f"models/{name}") for name in MODELS]
         + [("wheel_loader", "models/wheel_loader.toml"), ("vehicle", "models/vehicle_saloon.toml")])
READERS = {"job": _read_job, "model": _read_model, "wheel_loader": _read_wheel_loader, "vehicle": _read_vehicle}


@pytest.fixture(scope="module")
def warm(work) -> None:
    """Each reader once on its unmutated file: the first call compiles kernels, outside the deadlines."""
    for kind, name in FILES:
        READERS[kind](work / name)


#: examples per bundled file; ROADLOAD_FUZZ_EXAMPLES=2000 for a longer hunt
EXAMPLES_PER_FILE = int(os.environ.get("ROADLOAD_FUZZ_EXAMPLES", "40"))
FUZZ = settings(max_examples=EXAMPLES_PER_FILE, deadline=2000, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


@pytest.mark.parametrize(("kind", "name"), FILES)
@FUZZ
@given(data=st.data())
def test_mutated_file_gives_a_result_or_a_roadload_error(work, warm, kind, name, data):
    source = work / name
    base = tomllib.loads(source.read_text())
    target = source.with_name(f"fuzz_{source.name}")
    if data.draw(st.integers(0, 4)) == 0:
        target.write_text(data.draw(mutated_text(source.read_text())), encoding="utf-8")
    else:
        target.write_text(dumps(data.draw(mutated(base))), encoding="utf-8")
    _outcome(READERS[kind], target)


def test_writer_round_trips_every_bundled_file(work):
    """The fuzz writes what tomllib reads back unchanged (else it would fuzz its own writer)."""
    for _, name in FILES:
        base = tomllib.loads((work / name).read_text())
        back = tomllib.loads(dumps(base))
        assert json.dumps(back, sort_keys=True) == json.dumps(base, sort_keys=True)


SMALL_JOB = {
    "name": "small",
    "source": {"kind": "road", "road_class": "C", "length": 20.0, "dx": 0.05, "seed": 1, "speed": 20.0,
               "rate": 200.0},
    "model": {"kind": "quarter_car", "sprung_mass": 350.0, "unsprung_mass": 40.0, "spring_stiffness": 25000.0,
              "damping": 1800.0, "tyre_stiffness": 200000.0},
    "outputs": {"plots": False, "rainflow": ["tyre_force"]},
}


@settings(max_examples=int(os.environ.get("ROADLOAD_FUZZ_END_TO_END", "6")), deadline=None, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_a_few_mutated_jobs_end_to_end(work, warm, tmp_path_factory, capsys, data):
    """Through the command line, a quarter-car road job (20 m) or the conditioning-only measurement job:
    exit 0 with a results folder, or exit 2 with one line and no folder."""
    which = data.draw(st.sampled_from(["small", "measurement"]))
    base = SMALL_JOB if which == "small" else tomllib.loads((work / JOBS[2]).read_text())
    table = data.draw(mutated(base))
    if which == "small":  # keep the run small: no length, dx or rate that asks for millions of samples
        source = table.get("source")
        if isinstance(source, dict):
            for key, low, high in (("length", 0, 200.0), ("dx", 0.01, 10.0), ("rate", 0, 2000.0)):
                v = source.get(key)
                if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) \
                        and v > 0 and not low <= v <= high:
                    source[key] = high
    job = work / "fuzz_end_to_end.toml"
    job.write_text(dumps(table), encoding="utf-8")
    out = tmp_path_factory.mktemp("e2e") / "out"
    capsys.readouterr()
    code = main(["run", str(job), "--out", str(out), "-q"])
    err = capsys.readouterr().err.strip()
    event(f"exit {code}")
    assert code in (0, 2), err
    if code == 2:
        assert err.startswith("roadload: error:") and "\n" not in err, err
        assert not out.exists()
    else:
        assert (out / "summary.json").is_file()


# --- crashes the fuzz found, kept as explicit examples ----------------------------------------------------

@pytest.mark.parametrize("points", ['["", 1.0, 2.0]', '[[1.0, 2.0, 3.0], [1.0, 2.0]]', '{x = 1}', '"abc"',
                                    '[[1.0, 2.0, 3.0], [1.0, 2.0, nan], [0.0, 0.0, 0.0]]'])
def test_wheel_loader_cab_mount_points_not_numbers(work, points):
    """[cab_mounts] points = text, ragged rows or NaN: numpy's ValueError reached the user."""
    text = (work / "models/wheel_loader.toml").read_text()
    start = text.index("points", text.index("[cab_mounts]"))
    end = text.index("]]", start) + 2
    bad = work / "models" / "fuzz_cab_points.toml"
    bad.write_text(text[:start] + f"points = {points}" + text[end:])
    with pytest.raises(RoadloadError, match=r"\[cab_mounts\]: key 'points' must be >= 3 points"):
        load_wheel_loader(bad)


def test_wheel_loader_lift_cylinder_of_zero_length(work):
    """[boom_support] cylinder_boom = cylinder_frame (a hardpoint copied onto another): 0/0 gave a NaN
    preload (a RuntimeWarning, then silently wrong loads); now one error naming both keys."""
    text = (work / "models/wheel_loader.toml").read_text()
    table = tomllib.loads(text)
    table["boom_support"]["cylinder_boom"] = list(table["boom_support"]["cylinder_frame"])
    bad = work / "models" / "fuzz_cylinder.toml"
    bad.write_text(dumps(table))
    with pytest.raises(RoadloadError, match="cylinder_frame and cylinder_boom coincide"):
        _read_wheel_loader(bad)
