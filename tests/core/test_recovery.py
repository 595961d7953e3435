"""Recovery figures and algebraic connectivity on hand-made cases."""

import numpy as np
import pytest

from sandbox.core.recovery import algebraic_connectivity, coverage_limit, recovery


def test_lambda2_of_known_graphs():
    # path on 3 nodes: Laplacian eigenvalues 0, 1, 3
    assert algebraic_connectivity(3, np.array([[0, 1], [1, 2]])) == pytest.approx(1.0)
    # complete graph K4: lambda_2 = n = 4
    k4 = np.array([[i, j] for i in range(4) for j in range(i + 1, 4)])
    assert algebraic_connectivity(4, k4) == pytest.approx(4.0)
    # two components: 0
    assert algebraic_connectivity(4, np.array([[0, 1], [2, 3]])) == 0.0
    assert algebraic_connectivity(1, np.zeros((0, 2))) == 0.0
    # a cycle C5: 2 - 2 cos(2 pi / 5)
    c5 = np.array([[i, (i + 1) % 5] for i in range(5)])
    assert algebraic_connectivity(5, c5) == pytest.approx(2 - 2 * np.cos(2 * np.pi / 5))


def test_recovery_of_a_dip_and_climb():
    cov = [0.6, 0.6, 0.6, 0.3, 0.35, 0.5, 0.55, 0.58]
    comp = [1, 1, 1, 2, 2, 1, 1, 1]
    r = recovery(cov, comp, fault_step=3, before=0.6, limit_after=1.0, fraction=0.9)
    assert r["dip"] == 0.3
    assert r["time_to_reconnect"] == 2  # components == 1 at step 5
    assert r["time_to_recover"] == 3  # 0.55 >= 0.54 at step 6
    assert r["area_time_lost"] == pytest.approx(0.3 + 0.25 + 0.1 + 0.05 + 0.02)
    assert r["final_coverage"] == 0.58 and r["coverage_before"] == 0.6


def test_recovery_to_the_survivors_limit_and_never():
    cov = [0.8, 0.5, 0.52, 0.53]
    comp = [1, 1, 1, 1]
    # 0.9 of min(0.8, 0.55) = 0.495: reached at once
    assert recovery(cov, comp, 1, before=0.8, limit_after=0.55)["time_to_recover"] == 0
    r = recovery(cov, [1, 3, 3, 2], 1, before=0.8, limit_after=1.0)
    assert r["time_to_recover"] is None and r["time_to_reconnect"] is None


def test_bad_arguments_name_themselves():
    with pytest.raises(ValueError, match="fraction"):
        recovery([0.1], [1], 0, 0.1, 1.0, fraction=0)
    with pytest.raises(ValueError, match="fault_step"):
        recovery([0.1], [1], 5, 0.1, 1.0)


def test_coverage_limit():
    assert coverage_limit(8, 0.2, 4.0) == pytest.approx(8 * np.pi * 0.04 / 4)
    assert coverage_limit(100, 0.2, 1.0) == 1.0
