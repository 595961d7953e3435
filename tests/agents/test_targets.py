"""Random training targets: every one drawn is a valid polygon."""

import numpy as np
import shapely

import agents.targets as targets
from sandbox.core.catalog import load


def test_a_wide_target_that_rounding_would_break_is_drawn_again(monkeypatch):
    # a square with a slit 1e-6 wide: valid as drawn, self-touching once shrunk and rounded to 4 decimals
    slit = [[0, 0], [1, 0], [1, 1], [0.5000005, 1], [0.5000005, 0.3], [0.4999995, 0.3], [0.4999995, 1], [0, 1]]
    assert shapely.Polygon(slit).is_valid
    square = [[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]]
    drawn = iter([(slit, []), (square, [])])
    monkeypatch.setattr(targets, "random_target", lambda rng: next(drawn))
    s = targets.wide_scenario(load("paper-exp1-n4"), np.random.default_rng(0))
    assert shapely.Polygon(s.target).is_valid and len(s.target) == 4
