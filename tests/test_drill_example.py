"""An example failure-injection test: copy this file to write your own drills.

Each test builds a session with a policy, runs it until the swarm has formed,
injects a fault and asserts how the swarm recovers. The assertions fail with
one message naming the metric, the threshold and the value seen.
"""

import pytest

from sandbox.testing import assert_connected, assert_recovers
from tests.helpers import session


@pytest.mark.parametrize("seed", [0, 1])
def test_lloyd_recovers_after_losing_two_of_eight(seed):
    sb = session("paper-exp1-n8", policy="lloyd", seed=seed)
    sb.run(75)  # let the swarm spread out and cover the target
    assert sb.metrics()["components"] == 1
    sb.kill(["uav_2", "uav_5"])
    assert_connected(sb, within=40)
    assert_recovers(sb, to=0.9, within=75)


def test_a_swarm_that_cannot_move_does_not_recover():
    sb = session("paper-exp1-n8", policy="lloyd", seed=0)
    sb.run(75)
    sb.kill(["uav_0", "uav_1", "uav_2", "uav_3"])
    from agents.policies import make_policy

    sb.set_policy(lambda env: make_policy("idle", env))
    with pytest.raises(AssertionError, match=r"connected_coverage did not recover to .* within 10 steps"):
        assert_recovers(sb, to=0.99, within=10)
