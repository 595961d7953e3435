"""Fault specs (scenario tables and --fault strings) and what each fault does to links, thrust, sensing."""

import numpy as np
import pytest

from sandbox.core.errors import UserError
from sandbox.core.fault_effects import FaultEffects
from sandbox.core.faults import fault_from_table, parse_fault_spec

NAMES = [f"uav_{i}" for i in range(6)]
LAYOUT = {
    "self_pos": slice(0, 2),
    "target_centroid": slice(4, 6),
    "target_box": slice(6, 10),
    "neighbours": slice(10, 20),
    "meeting_point": slice(20, 22),
    "ranges": slice(22, 24),
    "cell_centroid": slice(24, 26),
    "cell_area": slice(26, 27),
}


def test_spec_strings_and_tables_give_the_same_fault():
    a = parse_fault_spec("link_burst:p_fail=0.2,mean_outage=5,start=10,end=40,agents=uav_1|uav_2", NAMES)
    b = fault_from_table(
        {"kind": "link_burst", "p_fail": 0.2, "mean_outage": 5, "start": 10, "end": 40, "agents": ["uav_1", "uav_2"]},
        "faults[0]",
        NAMES,
    )
    assert a == b and a.active(10) and a.active(39) and not a.active(40) and not a.active(9)
    z = parse_fault_spec("jam_zone:polygon=0;0/1;0/1;1/0;1", NAMES)
    assert z.params["polygon"] == ((0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0))
    cut = parse_fault_spec("link_cut:pairs=uav_0-uav_1/uav_2-uav_3", NAMES)
    assert cut.params["pairs"] == (("uav_0", "uav_1"), ("uav_2", "uav_3"))
    assert parse_fault_spec("wind:force=0.5;-0.25", NAMES).params["force"] == (0.5, -0.25)


@pytest.mark.parametrize(
    "spec, field",
    [
        ("gremlins:p=1", "kind"),
        ("link_dropout:p=1.5", "p"),
        ("link_dropout:q=0.5", "q"),
        ("link_dropout:", "p"),
        ("stale_obs:delay=-2", "delay"),
        ("link_cut:pairs=uav_0-uav_9", "pairs"),
        ("jam_zone:polygon=0;0/1;1/1;0/0;1", "polygon"),  # a bow tie
        ("link_dropout:p=0.1,start=20,end=10", "end"),
        ("stuck_action:action=7", "action"),
        ("link_dropout:p=0.1,agents=uav_42", "agents"),
        ("link_dropout p=0.1", "p"),
    ],
)
def test_bad_specs_are_one_line_naming_the_field(spec, field):
    with pytest.raises(UserError) as info:
        parse_fault_spec(spec, NAMES)
    msg = str(info.value)
    assert len(msg.splitlines()) == 1 and msg.startswith("--fault") and field in msg


def _edges(n):
    return np.array([[i, j] for i in range(n) for j in range(i + 1, n)])


def test_dropout_zero_and_one():
    live, pos, edges = np.arange(4), np.zeros((4, 2)), _edges(4)
    rng = np.random.default_rng(0)
    none = FaultEffects([parse_fault_spec("link_dropout:p=0", NAMES)], 0.5)
    assert not none.failed_links(0, live, pos, edges, rng).any()
    every = FaultEffects([parse_fault_spec("link_dropout:p=1", NAMES)], 0.5)
    assert every.failed_links(0, live, pos, edges, rng).all()


def test_jam_zone_cuts_exactly_the_links_with_an_end_inside():
    pos = np.array([[-0.5, 0.0], [-0.3, 0.0], [0.3, 0.0], [0.5, 0.0]])
    fx = FaultEffects([parse_fault_spec("jam_zone:polygon=0;-1/1;-1/1;1/0;1", NAMES)], 2.0)
    edges = _edges(4)
    failed = fx.failed_links(0, np.arange(4), pos, edges, np.random.default_rng(0))
    expect = [(2 in e) or (3 in e) for e in edges.tolist()]
    assert failed.tolist() == expect


def test_link_cut_uses_world_indices_and_agents_subset_limits_a_fault():
    live = np.array([0, 2, 3, 5])  # uav_1 and uav_4 are dead
    edges = _edges(4)
    fx = FaultEffects([parse_fault_spec("link_cut:pairs=uav_2-uav_5", NAMES)], 1.0)
    failed = fx.failed_links(0, live, np.zeros((4, 2)), edges, np.random.default_rng(0))
    assert [tuple(live[e]) for e in edges[failed]] == [(2, 5)]
    only = FaultEffects([parse_fault_spec("link_dropout:p=1,agents=uav_0", NAMES)], 1.0)
    failed = only.failed_links(0, live, np.zeros((4, 2)), edges, np.random.default_rng(0))
    assert all(0 in tuple(live[e]) for e in edges[failed]) and failed.sum() == 3


def test_burst_outages_last_mean_outage_steps():
    fx = FaultEffects([parse_fault_spec("link_burst:p_fail=0.05,mean_outage=8", NAMES)], 1.0)
    rng = np.random.default_rng(1)
    edges, live, pos = _edges(2), np.arange(2), np.zeros((2, 2))
    states = [bool(fx.failed_links(t, live, pos, edges, rng)[0]) for t in range(40_000)]
    runs, cur = [], 0
    for s in states:
        if s:
            cur += 1
        elif cur:
            runs.append(cur)
            cur = 0
    assert np.mean(runs) == pytest.approx(8, rel=0.1)
    # stationary share of down time: p / (p + 1/mean)
    assert np.mean(states) == pytest.approx(0.05 / (0.05 + 1 / 8), rel=0.1)


def test_thrust_faults():
    th = np.ones((3, 2))
    pos = np.array([[0.0, 0.0], [0.5, 0.5], [-0.5, -0.5]])
    weak = FaultEffects([parse_fault_spec("weak_thrust:factor=0.25,agents=uav_1", NAMES)], 1.0)
    assert weak.thrust(0, th, lambda: pos).tolist() == [[1, 1], [0.25, 0.25], [1, 1]]
    assert th.tolist() == [[1, 1]] * 3  # not modified in place
    stuck = FaultEffects([parse_fault_spec("stuck_action:action=4", NAMES)], 1.0)
    assert not stuck.thrust(0, th, lambda: pos).any()
    wind = FaultEffects([parse_fault_spec("wind:force=0.5;0,polygon=0;0/1;0/1;1/0;1", NAMES)], 1.0)
    assert wind.thrust(0, th, lambda: pos)[:, 0].tolist() == [1.0, 1.5, 1.0]


def test_sensing_faults():
    live = np.array([0, 1])
    obs = np.arange(54, dtype=np.float32).reshape(2, 27)
    obs[:, 14] = 1.0  # first neighbour slot present (its mask column)
    obs[:, 19] = 0.0  # second slot empty
    obs[:, 22], obs[:, 24:26] = 0.5, 0.25  # coverage radius; a cell centroid half a radius away
    obs[:, 26] = (0.3, 0.0)  # uav_1's cell is empty
    rng = np.random.default_rng(0)
    blind = FaultEffects([parse_fault_spec("blind:agents=uav_1", NAMES)], 1.0)
    out = blind.observe(0, live, obs, LAYOUT, np.ones(2), 2, rng)
    assert (out[1, 10:20] == 0).all() and (out[0] == obs[0]).all()
    stale = FaultEffects([parse_fault_spec("stale_obs:delay=2", NAMES)], 1.0)
    seen = [stale.observe(t, live, obs + t, LAYOUT, np.ones(2), 2, rng) for t in range(5)]
    assert np.array_equal(seen[4], obs + 2) and np.array_equal(seen[1], obs + 0)
    zero = FaultEffects([parse_fault_spec("stale_obs:delay=0", NAMES)], 1.0)
    assert np.array_equal(zero.observe(0, live, obs, LAYOUT, np.ones(2), 2, rng), obs)
    noisy = FaultEffects([parse_fault_spec("position_noise:std=0.1", NAMES)], 1.0)
    out = noisy.observe(0, live, obs, LAYOUT, np.ones(2), 2, rng)
    d = out - obs
    assert np.abs(d[:, 0:2]).max() > 0 and np.allclose(d[:, 4:6], -d[:, 0:2], atol=1e-5) and np.allclose(d[:, 2:4], 0)
    assert np.allclose(d[:, 15:20], 0)  # the empty second slot gets no noise
    assert np.allclose(d[:, 20:22], d[:, 4:6], atol=1e-5)  # the meeting point moves with the centroid
    assert np.allclose(d[0, 24:26], d[0, 4:6] / 0.5, atol=1e-5)  # so does the cell's, in radii
    assert np.allclose(d[1, 24:26], 0) and np.allclose(d[:, 26], 0)  # an empty cell has none; areas stay


def test_a_spec_with_a_line_break_is_still_one_line():
    for spec in ("jam\nzone:start=3", "wind\u2028:force=1", "link_dropout:q\rr=0.1"):
        with pytest.raises(UserError) as info:
            parse_fault_spec(spec, ["uav_0", "uav_1"])
        msg = str(info.value)
        assert len(msg.splitlines()) == 1 and msg.startswith("--fault")
    assert str(UserError("a\nb\tc")) == "a\\nb\\tc"  # the base class escapes whatever a message quotes
