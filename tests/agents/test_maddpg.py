"""Plain MADDPG's pieces: the action mapping, the shared critic, the replay buffer, the losses, exploration."""

import numpy as np
import torch

from agents.maddpg import (
    ACTION_COUNT,
    MADDPG,
    Batch,
    Critic,
    ReplayBuffer,
    critic_loss,
    optimizer_step,
    soft_to_thrust,
)
from agents.rollout import thrust_to_weights
from sandbox import OBS_SIZE


def test_soft_to_thrust_reads_the_five_actions():
    eye = np.eye(5)
    np.testing.assert_array_equal(soft_to_thrust(eye), [[0, 1], [-1, 0], [0, -1], [1, 0], [0, 0]])


def test_thrust_to_weights_inverts_soft_to_thrust():
    t = np.array([[0.5, 0.0], [-0.25, 0.0], [0.0, 1.0], [0.0, 0.0], [0.3, -0.4]])
    w = thrust_to_weights(t)
    np.testing.assert_allclose(w.sum(1), 1.0)
    assert (w >= 0).all()
    np.testing.assert_allclose(soft_to_thrust(w), t, atol=1e-6)


def test_critic_masks_dead_agents():
    torch.manual_seed(0)
    critic = Critic(max_agents=4)
    obs = torch.randn(3, 4, OBS_SIZE)
    act = torch.softmax(torch.randn(3, 4, ACTION_COUNT), -1)
    alive = torch.tensor([[1, 1, 1, 0]] * 3, dtype=torch.float32)
    q1 = critic(obs, act, alive, act)
    obs2, act2 = obs.clone(), act.clone()
    obs2[:, 3] = torch.randn(3, OBS_SIZE) * 100  # whatever a dead slot holds must not matter
    act2[:, 3] = 0.3
    q2 = critic(obs2, act2, alive, act2)
    torch.testing.assert_close(q1[:, :3], q2[:, :3])
    assert q1.shape == (3, 4)
    # and a live slot's action does matter to the other rows (the pooled encoding sees it)
    act3 = act.clone()
    act3[:, 1] = torch.tensor([1.0, 0, 0, 0, 0])
    assert not torch.allclose(critic(obs, act3, alive, act3)[:, 0], q1[:, 0])


def _filled(capacity, m, n):
    buf = ReplayBuffer(capacity=capacity, max_agents=m)
    for i in range(n):
        o = np.full((m, OBS_SIZE), i, dtype=np.float32)
        buf.add(o, np.zeros((m, 5)), np.full(m, float(i)), o + 1, np.ones(m), np.ones(m), np.zeros(m))
    return buf


def test_replay_buffer_wraps_and_samples_batches():
    buf = _filled(5, 2, 7)
    assert len(buf) == 5
    assert sorted(buf.rew[:, 0].tolist()) == [2, 3, 4, 5, 6]
    b = buf.sample(16, np.random.default_rng(0))
    assert isinstance(b, Batch) and b.obs.shape == (16, 2, OBS_SIZE)
    torch.testing.assert_close(b.next_obs, b.obs + 1)


def test_replay_buffer_state_round_trip_samples_the_same():
    for n in (3, 7):  # not wrapped, wrapped
        buf = _filled(5, 2, n)
        copy = ReplayBuffer(5, 2)
        copy.load_state(buf.state())
        assert (copy.size, copy.next) == (buf.size, buf.next)
        a, b = buf.sample(8, np.random.default_rng(3)), copy.sample(8, np.random.default_rng(3))
        for x, y in zip(a, b):
            torch.testing.assert_close(x, y)


def test_critic_loss_falls_towards_the_rewards():
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    algo = MADDPG(max_agents=2, lr=0.01)
    buf = ReplayBuffer(256, 2)
    for _ in range(256):
        o = rng.normal(size=(2, OBS_SIZE)).astype(np.float32)
        buf.add(o, np.full((2, 5), 0.2), np.array([1.0, 1.0]), o, np.ones(2), np.ones(2), np.zeros(2))
    losses = []
    for _ in range(150):
        loss, _ = critic_loss(algo, buf.sample(128, rng), gamma=0.0, reward_scale=1.0)
        optimizer_step(algo.critic_opt, algo.critic.parameters(), loss)
        losses.append(loss.item())
    assert losses[-1] < 0.1 * losses[0]


def test_explore_numpy_forward_pass_equals_the_torch_actor():
    torch.manual_seed(0)
    algo = MADDPG(max_agents=4, hidden=(32, 16))
    obs = np.random.default_rng(0).normal(size=(6, OBS_SIZE)).astype(np.float32)
    with torch.no_grad():
        logits = algo.actor(torch.from_numpy(obs)).numpy()
    np.testing.assert_allclose(algo.np_logits(obs.copy()), logits, rtol=1e-5, atol=1e-5)
    # explore is the softmax of those logits plus Gumbel noise drawn from the given generator
    w = algo.explore(obs.copy(), np.random.default_rng(7))
    g = -np.log(-np.log(np.random.default_rng(7).uniform(1e-10, 1.0, size=logits.shape)))
    want = torch.softmax(torch.from_numpy(logits + g), dim=-1).numpy()
    np.testing.assert_allclose(w, want, rtol=1e-5, atol=1e-6)
    # after an actor step the copy follows the new weights
    with torch.no_grad():
        algo.actor.net[0].bias.add_(1.0)
    algo.actor_changed()
    with torch.no_grad():
        logits2 = algo.actor(torch.from_numpy(obs)).numpy()
    assert not np.allclose(logits2, logits)
    np.testing.assert_allclose(algo.np_logits(obs.copy()), logits2, rtol=1e-5, atol=1e-5)


def test_soft_update_moves_targets_by_tau():
    algo = MADDPG(max_agents=2, hidden=(8,))
    with torch.no_grad():
        for p in algo.actor.parameters():
            p.fill_(1.0)
        for p in algo.actor_t.parameters():
            p.fill_(0.0)
    algo.soft_update(0.25)
    for p in algo.actor_t.parameters():
        torch.testing.assert_close(p, torch.full_like(p, 0.25))
