"""Event tables, conditions and the victim rules (cut vertices, degree, coverage) on hand-made graphs."""

import numpy as np
import pytest

from sandbox.core.errors import UserError
from sandbox.core.events import (
    Event,
    articulation_points,
    choose_victims,
    event_from_table,
    holds,
    parse_condition,
    random_victims,
)

NAMES = [f"uav_{i}" for i in range(8)]


def test_tables_become_events():
    e = event_from_table({"step": 75, "kill_random": 2}, "events[0]", NAMES, 150)
    assert e == Event(step=75, kill_random=2)
    w = event_from_table(
        {"when": "connected_coverage >= 0.6", "kill_where": "articulation_point", "count": 2}, "e", NAMES, 150
    )
    assert w.when == "connected_coverage >= 0.6" and w.count == 2 and w.step is None
    a = event_from_table({"step": 3, "add": [[0, 0.5]], "revive": ["uav_1"]}, "e", NAMES, 150)
    assert a.add == ((0.0, 0.5),) and a.revive == ("uav_1",)
    assert "kill 2 random" in e.describe() and w.describe().startswith("when connected_coverage")


@pytest.mark.parametrize(
    "table, field",
    [
        ({"kill": ["uav_1"]}, "exactly one of"),
        ({"step": 1, "when": "alive > 2", "kill": ["uav_1"]}, "exactly one of"),
        ({"step": 150, "kill": ["uav_1"]}, "events[0].step"),
        ({"step": 5}, "does nothing"),
        ({"step": 5, "kill_random": 9}, "kill_random"),
        ({"step": 5, "kill_where": "tallest"}, "kill_where"),
        ({"step": 5, "count": 2}, "count"),
        ({"step": 5, "kill": ["uav_8"]}, "events[0].kill: unknown agent"),
        ({"when": "coverage >= 0.6", "kill": ["uav_1"]}, "unknown metric"),
        ({"when": "connected_coverage >> 0.6", "kill": ["uav_1"]}, "METRIC OP NUMBER"),
        ({"step": 5, "add": [[0, float("nan")]]}, "add[0]"),
        ({"step": 5, "explode": True}, "explode"),
    ],
)
def test_bad_tables_are_one_line(table, field):
    with pytest.raises(UserError) as info:
        event_from_table(table, "events[0]", NAMES, 150)
    msg = str(info.value)
    assert len(msg.splitlines()) == 1 and field in msg and msg.startswith("events[0]")


def test_conditions():
    c = parse_condition("connected_coverage >= 0.6", "w")
    assert holds(c, {"connected_coverage": 0.6}) and not holds(c, {"connected_coverage": 0.59})
    assert holds(parse_condition("components != 1", "w"), {"components": 2})


def test_articulation_points():
    path = np.array([[0, 1], [1, 2], [2, 3]])
    assert articulation_points(4, path).tolist() == [1, 2]
    cycle = np.array([[0, 1], [1, 2], [2, 3], [0, 3]])
    assert articulation_points(4, cycle).tolist() == []
    # two triangles sharing node 2, plus a pendant 5 on node 4
    bow = np.array([[0, 1], [0, 2], [1, 2], [2, 3], [2, 4], [3, 4], [4, 5]])
    assert articulation_points(6, bow).tolist() == [2, 4]
    star = np.array([[0, k] for k in range(1, 5)])
    assert articulation_points(5, star).tolist() == [0]
    assert articulation_points(3, np.zeros((0, 2), dtype=np.int64)).tolist() == []


def test_victim_rules():
    bow = np.array([[0, 1], [0, 2], [1, 2], [2, 3], [2, 4], [3, 4], [4, 5]])
    assert choose_victims("highest_degree", 2, 6, bow, np.zeros(6)) == [2, 4]
    assert choose_victims("articulation_point", 1, 6, bow, np.zeros(6)) == [2]
    assert choose_victims("articulation_point", 5, 6, bow, np.zeros(6)) == [2, 4]
    area = np.array([0.1, 0.5, 0.2, 0.5, 0.0, 0.3])
    assert choose_victims("most_coverage", 3, 6, bow, area) == [1, 3, 5]


def test_random_victims_follow_the_generator():
    a = random_victims(2, [0, 2, 3, 5, 7], np.random.default_rng(4))
    b = random_victims(2, [0, 2, 3, 5, 7], np.random.default_rng(4))
    assert a == b and len(set(a)) == 2 and set(a) <= {0, 2, 3, 5, 7}
    assert random_victims(9, [1, 2], np.random.default_rng(0)) == [1, 2]
