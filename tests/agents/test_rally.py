"""The ``learned-rally`` policy: the learned actor with the scripted rally opening."""

import json

import numpy as np
import pytest

from agents.learned import LearnedPolicy
from agents.policies import available_policies, make_policy
from agents.rally import RALLY_STEPS, RallyPolicy, rally_thrust
from main import main
from sandbox.core.catalog import load
from sandbox.core.env import CoverageEnv
from sandbox.core.errors import UserError
from sandbox.core.observation import OBS_SIZE, OBS_SLICES

SHARE = OBS_SLICES["fleet_share"].start


def test_a_uav_short_of_the_fleet_heads_for_the_centroid_and_a_whole_swarm_is_left_to_the_actor():
    row = np.zeros(OBS_SIZE, np.float32)
    row[OBS_SLICES["target_centroid"]] = (0.3, -0.4)
    row[SHARE] = 0.5
    assert np.allclose(rally_thrust(row), (0.6, -0.8))
    row[SHARE] = 1.0
    assert rally_thrust(row) is None
    row[SHARE], row[OBS_SLICES["target_centroid"]] = 0.5, (0.0, 0.0)
    assert rally_thrust(row) is None  # already at the centroid: the actor flies it


def test_the_opening_overrides_only_the_short_uavs_and_only_for_its_steps():
    env = CoverageEnv(load("holdout-r008-n8-s"), reward_path="exact")
    inner = LearnedPolicy.from_checkpoint(None)
    policy = RallyPolicy(inner)
    obs, _ = env.reset(seed=0)
    overridden = 0
    for t in range(RALLY_STEPS + 3):
        got, plain = policy.act(env, obs), inner.act(env, obs)
        assert set(got) == set(plain) == set(env.agents)
        for name in got:
            short = obs[name][SHARE] < 1
            if t < RALLY_STEPS and short:
                to = obs[name][OBS_SLICES["target_centroid"]]
                assert np.allclose(got[name], to / np.hypot(*to), atol=1e-6)
                overridden += 1
            else:
                assert np.array_equal(got[name], plain[name])
        obs, *_ = env.step(got)
    assert overridden > 0  # the S corridor's swarm starts in pieces


def test_learned_rally_is_a_policy_of_every_command_and_takes_an_actor(capsys):
    env = CoverageEnv(load("paper-exp1-n4"))
    assert isinstance(make_policy("learned-rally", env, actor="assets/scratch_actor.pt"), RallyPolicy)
    assert "learned-rally" in available_policies()
    with pytest.raises(
        UserError,
        match="only used with --policy learned or learned-rally or learned-links or learned-compact or learned-compact-small or learned-sym or learned-polish or learned-hold or learned-fill or learned-relocate, not 'lloyd'",
    ):
        make_policy("lloyd", env, actor="assets/scratch_actor.pt")
    shares = {}
    for name, actor in [("learned", "maddpg"), ("learned-rally", "maddpg"), ("learned-links", None)]:
        more = ["--actor", f"assets/{actor}_actor.pt"] if actor else []
        assert main(["eval", "holdout-r008-n8-s", "--policy", name, "--episodes", "3", "--json", *more]) == 0
        r = json.loads(capsys.readouterr().out)
        shares[name, actor] = r["coverage_mean"] / r["limit"]
    # in the S corridor the MADDPG actor's groups never meet (43% of the limit over these 3 episodes); met
    # by the opening, they cover 87% of it; the default policy's groups meet without it (98%, docs/training.md)
    assert shares["learned", "maddpg"] < 0.6 and shares["learned-rally", "maddpg"] > 0.8
    assert shares["learned-links", None] > 0.9
