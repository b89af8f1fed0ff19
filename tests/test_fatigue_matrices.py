"""Range-mean and from-to matrices: conservation of counts, placement, and the plot."""

import numpy as np
import pytest

from roadload import fatigue
from roadload.errors import InputError
from roadload.fatigue._plots import plot_matrix, plot_sn_curve

ASTM_EXAMPLE = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0]


def test_matrices_conserve_counts_random():
    """Binning loses nothing: matrix sums equal the table's total count (half cycles 0.5)."""
    x = np.cumsum(np.random.default_rng(0).normal(size=5000))
    c = fatigue.rainflow(x)
    assert fatigue.range_mean_matrix(c, 20, 15).counts.sum() == pytest.approx(c.total_count)
    assert fatigue.from_to_matrix(c, 24).counts.sum() == pytest.approx(c.total_count)


def test_astm_example_from_to_cells():
    """ASTM E1049 example, unit bins on [-4.5, 5.5]: the full cycle -1 -> 3 sits in cell
    (from -1, to 3) with count 1; the 5 -> -4 half cycle in (5, -4) with 0.5."""
    c = fatigue.rainflow(ASTM_EXAMPLE)
    m = fatigue.from_to_matrix(c, np.arange(-4.5, 6.0, 1.0))
    centres = m.row_centres
    cell = {(float(centres[i]), float(centres[j])): m.counts[i, j] for i, j in zip(*np.nonzero(m.counts),
                                                                                 strict=True)}
    assert cell[(-1.0, 3.0)] == 1.0 and cell[(5.0, -4.0)] == 0.5
    assert sum(cell.values()) == 4.0  # 1 full + 6 halves


def test_range_mean_cell_of_a_sine():
    """A sine of amplitude 2 about 1 (repeated block): all cycles in the cell of range 4, mean 1."""
    t = np.arange(640) / 64.0
    c = fatigue.rainflow(1.0 + 2.0 * np.sin(2 * np.pi * t), residue="repeat")
    m = fatigue.range_mean_matrix(c, np.array([0.0, 3.0, 5.0]), np.array([-1.0, 0.5, 1.5, 3.0]))
    np.testing.assert_allclose(m.counts, [[0, 0, 0], [0, c.total_count, 0]])


def test_bins_and_tables_checked():
    c = fatigue.rainflow(ASTM_EXAMPLE)
    with pytest.raises(InputError, match="outside the bins"):
        fatigue.from_to_matrix(c, np.array([-1.0, 0.0, 1.0]))
    with pytest.raises(InputError, match="no from/to"):
        fatigue.from_to_matrix(fatigue.CycleTable([1.0], [0.0], [1.0]))
    with pytest.raises(InputError, match="strictly increasing"):
        fatigue.range_mean_matrix(c, np.array([0.0, 0.0, 1.0]))


def test_plots_draw_the_matrix():
    """The plotted mesh holds the matrix counts (empty cells masked)."""
    c = fatigue.rainflow(ASTM_EXAMPLE)
    m = fatigue.range_mean_matrix(c, 5, 5)
    fig = plot_matrix(m, unit="Pa")
    mesh = fig.axes[0].collections[0]
    assert np.nansum(np.asarray(mesh.get_array(), dtype=float)) == pytest.approx(c.total_count)
    fig2 = plot_sn_curve(fatigue.SNCurve(5.0, 100e6, 1e6), c.amplitudes * 1e8, c.counts)
    assert len(fig2.axes[0].lines) == 2
