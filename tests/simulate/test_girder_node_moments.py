"""A girder's moment at a node of a slab-girder deck: the slab passes a couple to the girder
at each node, so the two elements that meet there end at different moments. The package
reads their mean, which converges with the mesh at second order, where either side
converges at first order (measured on the paper's deck, static peak of the line-3 girder's
moment for a unit load on the paper's lane, refinement 1 / 2 / 4:
  x = 13.145 m: mean 1.9994 / 2.0090 / 2.0114 m, right side 2.0966 / 2.0550 / 2.0338 m;
  x = 2.629 m:  mean 1.4934 / 1.4927 / 1.4902 m, right side 1.6344 / 1.5617 / 1.5245 m;
Richardson's limits 2.012 and 1.487 m)."""

import numpy as np
import pytest

from bvi_nb import paper, simulate
from bvi_nb.outputs import Output

LOADS = np.linspace(0.0, paper.SPAN, 401)


def _peaks(refinement: int, x: float) -> tuple[float, float, float]:
    """Static peaks [m] of the moment influence line at ``x``: at the node, just right
    and just left of it."""
    deck = paper.deck(refinement=refinement)
    line, h = 2 * refinement + 1, deck.x_nodes[1] - deck.x_nodes[0]  # y = 3.2004 m
    outputs = [Output("moment", line=line, x=x + d) for d in (0.0, 1e-6 * h, -1e-6 * h)]
    lines = simulate.influence_line(deck, outputs, LOADS, lane_y=paper.LANE_Y)
    return tuple(float(np.max(np.abs(lines[:, i]))) for i in range(3))


@pytest.mark.parametrize("x", [2.629, 13.145])  # paper nodes 10 and 38
def test_the_node_moment_is_the_mean_of_its_elements_and_converges(x):
    coarse, fine = _peaks(1, x), _peaks(2, x)
    # the node reads the mean of the two sides (their curves, not their peaks: 1e-6 m)
    deck = paper.deck()
    at = [Output("moment", line=3, x=x + d) for d in (0.0, 1e-9, -1e-9)]
    lines = simulate.influence_line(deck, at, LOADS, lane_y=paper.LANE_Y)
    assert np.max(np.abs(lines[:, 0] - 0.5 * (lines[:, 1] + lines[:, 2]))) < 1e-6
    # refinement 1 -> 2 moves the mean by 0.48 % (x = 13.145) and 0.05 % (2.629), a side
    # by 2.0 % and 4.7 %
    assert abs(coarse[0] / fine[0] - 1.0) < 0.015
    assert abs(coarse[1] / fine[1] - 1.0) > 3 * abs(coarse[0] / fine[0] - 1.0)

