"""Shared test set-up: the repository's paths and a non-interactive plotting backend.

Tests marked ``slow`` (registered in pyproject.toml) take more than about ten seconds; deselect them with
``-m "not slow"`` for a quick run. Optional extras not in ``[test]`` are skipped with ``pytest.importorskip``.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")  # plots are written to files, never shown

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository's root folder."""
    return ROOT


@pytest.fixture(scope="session")
def examples_dir() -> Path:
    """The ``examples/`` folder (example models, jobs, data)."""
    return ROOT / "examples"


#: tests measured at more than ~10 s on the shared 2-core CI machine (pytest --durations, 0.2.0 tree)
SLOW = {
    "tests/test_study_cli.py::test_bundled_example_study",  # 24 s
    "tests/test_study_resume.py::test_killed_study_resumes_without_repeating_or_losing",  # 22 s
    "tests/test_report_browser.py::test_report_opens_in_chromium",  # 6-13 s each, a browser per report
    "tests/test_study_dask.py::test_study_on_two_dask_workers_equals_serial",  # 12 s
    # the tiny five-link bumper study (its module fixture, ~40 designs of 1 s of dynamics): 70 s on a loaded machine
    "tests/test_study_five_link.py::test_doe_selects_two_ball_joints_and_the_ga_moves_their_y_and_z",
}


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.nodeid.split("[")[0] in SLOW:
            item.add_marker(pytest.mark.slow)
