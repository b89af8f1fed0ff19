"""Job files: every bad key or value is one clear line naming the file and the key (exit 2)."""

from pathlib import Path

import pytest

from roadload._io import results_folder
from roadload.cli import main
from roadload.errors import InputError
from roadload.jobs._schema import load_job

GOOD = """
name = "t"
[source]
kind = "road"
speed = 20.0
[model]
kind = "quarter_car"
sprung_mass = 350.0
unsprung_mass = 40.0
spring_stiffness = 25000.0
damping = 1800.0
tyre_stiffness = 200000.0
"""


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "job.toml"
    path.write_text(text)
    return path


def test_good_job_loads_with_defaults(tmp_path):
    job = load_job(_write(tmp_path, GOOD))
    assert job.source.road_class == "C"
    assert job.conditioning.bandpass == (4.0, 50.0)  # [SuspensionLoadsMethod]'s band is the default
    assert job.model.sprung_mass == 350.0


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (("speed = 20.0", "speed = -3.0"), r"key 'source\.speed': Input should be greater than 0"),
        (("sprung_mass = 350.0", "sprung_mas = 350.0"),
         r"key 'model\.sprung_mas' is unknown: did you mean 'sprung_mass'\?$"),
        (('kind = "road"', 'kind = "moon"'), r"key 'source'.*road.*measurement"),
        (("damping = 1800.0", 'damping = "soft"'), r"key 'model\.damping'"),
        (("speed = 20.0", "speed = 20.0\nroad_class = 'Z'"), r"key 'source\.road_class'"),
        (("[model]", "[conditioning]\nbandpass = [50.0, 4.0]\n[model]"), r"low cut-off 50.0 Hz must be below"),
    ],
)
def test_bad_job_names_file_and_key(tmp_path, capsys, edit, message):
    path = _write(tmp_path, GOOD.replace(*edit))
    with pytest.raises(InputError, match=message):
        load_job(path)
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and err.count("\n") == 1  # one line, no traceback
    assert not (tmp_path / "out").exists()


def test_not_toml_and_missing_file(tmp_path, capsys):
    path = _write(tmp_path, "name = \n")
    with pytest.raises(InputError, match="not valid TOML"):
        load_job(path)
    assert main(["run", str(tmp_path / "nope.toml")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_results_folder_is_atomic(tmp_path):
    """A failed write leaves the finished folder as it was and no staging folder behind."""
    target = tmp_path / "res"
    with results_folder(target) as folder:
        (folder / "a.txt").write_text("first")
    with pytest.raises(RuntimeError):
        with results_folder(target) as folder:
            (folder / "a.txt").write_text("second, half")
            raise RuntimeError("killed")
    assert (target / "a.txt").read_text() == "first"
    assert [p.name for p in tmp_path.iterdir()] == ["res"]
    with results_folder(target) as folder:
        (folder / "b.txt").write_text("third")
    assert sorted(p.name for p in target.iterdir()) == [".roadload-results", "b.txt"]  # the stamp: roadload wrote it


def test_binary_and_folder_model_files_are_one_line_errors(tmp_path, capsys):
    """A model file that is binary, or a folder, is a clear error (was a traceback in the model
    and wheel-loader readers before they shared one TOML reader)."""
    from roadload import suspension
    from roadload.models.wheel_loader._model import load_wheel_loader

    binary = tmp_path / "model.toml"
    binary.write_bytes(b"\xff\xfe\x00binary")
    with pytest.raises(InputError, match="not a text file"):
        suspension.load(binary)
    with pytest.raises(InputError, match="is not a file"):
        load_wheel_loader(tmp_path)
    assert main(["kinematics", str(binary), "--out", str(tmp_path / "k")]) == 2
    assert "not a text file" in capsys.readouterr().err
