"""The pymunk world: walls, collisions, kill/add/move and mouse dragging keep the physics valid."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sandbox.core.world import ACTION_VECTORS, ACTIONS, STAY, World, top_speed

BOUNDS = (-1.0, -1.0, 1.0, 1.0)
R = 0.03
# pymunk lets bodies overlap walls and each other by up to collision_slop (0.003 here) plus solver error
SLOP = 0.006


def push(world: World, action: str | dict[int, str], steps: int = 1) -> set[tuple[int, int]]:
    """Step with one action for every live UAV (or per-UAV actions); returns all contacts seen.
    After each step, the records the step returned are the ones a fresh read gives."""
    seen: set[tuple[int, int]] = set()
    for _ in range(steps):
        thrust = np.zeros((world.size, 2))
        for i in range(world.size):
            a = action if isinstance(action, str) else action.get(i, "stay")
            thrust[i] = ACTION_VECTORS[ACTIONS.index(a)]
        touched, records = world.step(thrust)
        seen |= touched
        for kept, read in zip(records, world.live_records()):
            np.testing.assert_array_equal(kept, read)
    return seen


def inside(world: World, slack: float = SLOP) -> bool:
    pos = world.positions()[world.alive]
    xmin, ymin, xmax, ymax = world.bounds
    return bool(
        np.all(pos[:, 0] >= xmin + R - slack)
        and np.all(pos[:, 0] <= xmax - R + slack)
        and np.all(pos[:, 1] >= ymin + R - slack)
        and np.all(pos[:, 1] <= ymax - R + slack)
    )


def test_action_order_and_speed_constants():
    assert ACTIONS == ("north", "west", "south", "east", "stay") and STAY == 4
    np.testing.assert_array_equal(ACTION_VECTORS, [[0, 1], [-1, 0], [0, -1], [1, 0], [0, 0]])
    w = World(BOUNDS, R)
    w.add_agent((-0.9, 0.0))
    push(w, "east", 12)
    assert w.velocities()[0, 0] == pytest.approx(top_speed(), rel=0.01)
    assert top_speed() == pytest.approx(1.27, abs=0.01)
    # from rest: one step of thrust, then "stay" until it stops, moves about 0.126
    w = World(BOUNDS, R)
    w.add_agent((0.0, 0.0))
    push(w, "north")
    push(w, "stay", 30)
    assert w.positions()[0, 1] == pytest.approx(0.126, abs=0.002)
    assert abs(w.velocities()[0, 1]) < 1e-6


def test_walls_stop_bodies_in_every_direction():
    for action, axis, sign in (("east", 0, 1), ("west", 0, -1), ("north", 1, 1), ("south", 1, -1)):
        w = World(BOUNDS, R)
        w.add_agent((0.0, 0.0))
        push(w, action, 40)  # about 50 units of travel at top speed against a wall 1 unit away
        assert inside(w)
        assert sign * w.positions()[0, axis] == pytest.approx(1.0 - R, abs=SLOP)


def test_bodies_collide_instead_of_passing_through():
    w = World(BOUNDS, R)
    a = w.add_agent((-0.3, 0.0))
    b = w.add_agent((0.3, 0.0))
    contacts = push(w, {a: "east", b: "west"}, 30)
    assert (a, b) in contacts
    pa, pb = w.positions()
    assert pa[0] < pb[0]  # still on their own sides
    assert np.hypot(*(pa - pb)) >= 2 * R - SLOP


def test_add_agent_clamps_into_the_walls():
    w = World(BOUNDS, R)
    i = w.add_agent((5.0, -5.0))
    assert i == 0 and w.size == 1
    np.testing.assert_allclose(w.positions()[0], [1.0 - R, -1.0 + R])
    j = w.add_agent((0.2, 0.1))
    assert j == 1
    np.testing.assert_allclose(w.positions()[1], [0.2, 0.1])


def test_kill_removes_the_body_and_leaves_a_wreck():
    w = World(BOUNDS, R)
    for x in (-0.2, 0.0, 0.2):
        w.add_agent((x, 0.0))
    push(w, "north", 3)
    wreck = w.positions()[1].copy()
    w.kill(1)
    assert list(w.alive) == [True, False, True]
    assert len(w.space.bodies) == 2 and len(w.space.shapes) == 2 + 4  # two UAVs, four walls
    push(w, "north", 3)
    np.testing.assert_array_equal(w.positions()[1], wreck)  # the wreck does not move
    np.testing.assert_array_equal(w.velocities()[1], [0.0, 0.0])
    assert w.positions()[0, 1] > wreck[1]  # the others do
    w.kill(1)  # twice: no-op
    with pytest.raises(ValueError):
        w.move_agent(1, (0.0, 0.0))
    # a body driven across the wreck's spot is not stopped by it
    w.move_agent(0, (wreck[0] - 0.3, wreck[1]))
    push(w, {0: "east"}, 6)
    assert w.positions()[0, 0] > wreck[0]


def test_add_after_kill_and_move_keep_physics_valid():
    w = World(BOUNDS, R)
    w.add_agent((0.0, 0.0))
    w.add_agent((0.5, 0.5))
    w.kill(0)
    k = w.add_agent((0.0, 0.0))
    assert k == 2 and list(w.alive) == [False, True, True]
    # move next to uav_1 and drive into it: a collision, no overlap
    w.move_agent(2, (0.3, 0.5))
    np.testing.assert_array_equal(w.positions()[2], [0.3, 0.5])
    np.testing.assert_array_equal(w.velocities()[2], [0.0, 0.0])
    contacts = push(w, {2: "east"}, 10)
    assert (1, 2) in contacts
    assert np.hypot(*(w.positions()[1] - w.positions()[2])) >= 2 * R - SLOP
    # a move outside the world is clamped inside the walls
    w.move_agent(2, (-3.0, 0.0))
    assert w.positions()[2, 0] == pytest.approx(-1.0 + R)


def test_random_steps_with_kills_adds_and_moves_stay_inside():
    rng = np.random.default_rng(7)
    w = World(BOUNDS, R)
    for p in rng.uniform(-0.9, 0.9, size=(20, 2)):
        w.add_agent(tuple(p))
    for t in range(300):
        live = np.flatnonzero(w.alive)
        if t % 37 == 5 and len(live) > 2:
            w.kill(int(rng.choice(live)))
        if t % 41 == 7:
            w.add_agent(tuple(rng.uniform(-1.5, 1.5, size=2)))
        if t % 29 == 3:
            w.move_agent(int(rng.choice(np.flatnonzero(w.alive))), tuple(rng.uniform(-1.2, 1.2, size=2)))
        _, records = w.step(ACTION_VECTORS[rng.integers(5, size=w.size)])
        for kept, read in zip(records, w.live_records()):
            np.testing.assert_array_equal(kept, read)
        # a body hitting a wall at top speed sinks in for a substep (<= 0.025), its centre never leaves
        assert inside(w, slack=R), f"a body left the world at step {t}"
        assert np.all(np.isfinite(w.positions())) and np.all(np.isfinite(w.velocities()))
    assert np.all(np.abs(w.velocities()[w.alive]) <= top_speed() * 1.5)
    push(w, "stay", 10)  # once pushing stops the solver resolves every overlap
    assert inside(w)
    pos = w.positions()[w.alive]
    d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    assert d.min() >= 2 * R - SLOP
    assert w.size == 20 + len(range(7, 300, 41))


def test_grab_drag_release_moves_the_body_toward_the_point():
    w = World(BOUNDS, R)
    w.add_agent((-0.5, -0.5))
    w.add_agent((0.5, 0.5))
    target = np.array([0.3, -0.4])
    w.grab(0, (-0.5, -0.5))
    assert w.grabbed == 0
    w.drag_to(tuple(target))
    dist = [np.hypot(*(w.positions()[0] - target))]
    for _ in range(15):
        push(w, "north")  # thrust is ignored for the grabbed body
        dist.append(np.hypot(*(w.positions()[0] - target)))
    assert dist[-1] < 0.05 < dist[0]
    assert all(b <= a + 1e-9 for a, b in zip(dist[:6], dist[1:6]))  # steadily closer at first
    w.release()
    assert w.grabbed is None and len(w.space.constraints) == 0
    before = w.positions()[0].copy()
    push(w, "north", 3)
    assert w.positions()[0, 1] > before[1]  # under its own thrust again
    # drag_to clamps the point inside the walls; grabbing a dead UAV does nothing
    w.grab(1, (0.5, 0.5))
    w.drag_to((9.0, 9.0))
    push(w, "stay", 30)
    assert inside(w)
    w.kill(1)
    assert w.grabbed is None and len(w.space.constraints) == 0
    w.grab(1, (0.0, 0.0))
    assert w.grabbed is None


def test_nearest_finds_live_uavs_only():
    w = World(BOUNDS, R)
    w.add_agent((0.0, 0.0))
    w.add_agent((0.1, 0.0))
    assert w.nearest((0.09, 0.0), 0.05) == 1
    w.kill(1)
    assert w.nearest((0.09, 0.0), 0.05) is None
    assert w.nearest((0.09, 0.0), 0.2) == 0
    assert math.isclose(w.positions()[1, 0], 0.1)


def test_a_uav_pressed_past_a_wall_is_put_back_and_the_kept_records_show_it():
    w = World(BOUNDS, R)
    w.add_agent((0.0, 0.0))
    w.add_agent((0.5, 0.5))
    w.bodies[1].position = (1.4, 0.5)  # as a crowd or a drag can press it, past the wall
    _, (live, rec) = w.step(np.zeros((w.size, 2)))
    for kept, read in zip((live, rec), w.live_records()):
        np.testing.assert_array_equal(kept, read)
    assert live.tolist() == [0, 1] and rec[1, 0] <= 1.0 - R + SLOP and tuple(rec[1, 2:]) == (0.0, 0.0)
