"""Screening with failed designs: the ranking still ranks (regression).

The report's tiny study lets the lower ball joint move 400 mm, so some DOE and Morris points
cannot be assembled. Morris cannot score an output with a failed trajectory point; the output
must then rank by its DOE main effects (the runner's stated rule), not drop out and leave every
variable with score 0, as it did.
"""

from pathlib import Path

import numpy as np

from roadload.study import _runner as runner
from roadload.study._execute import make_executor
from roadload.study._journal import Journal
from roadload.study._study_file import load_study

TINY_STUDY = Path(__file__).parent / "data" / "report" / "tiny_study.toml"


def test_ranking_survives_failed_morris_points(tmp_path):
    spec = load_study(TINY_STUDY)
    journal = Journal(tmp_path / "journal.sqlite", spec.fingerprint)
    result = runner.run_doe(spec, journal, make_executor(None, 1))
    failed = [r for r in result.doe_records + result.morris_records if r.status != "ok"]
    assert failed, "the test needs failed designs"
    scores = np.array([score for _, score in result.ranking])
    assert scores.max() == 1.0  # each output's scores are normalised by their maximum
    # every output here depends on the moved hardpoints: the DOE main effects are finite for the
    # outputs Morris had to skip, so at least one variable scores for each of them
    assert np.all(scores > 0)
