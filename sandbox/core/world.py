"""The pymunk world: one dynamic disk per UAV, static walls, thrust actions.

The world knows nothing about rewards or drawing. It keeps every UAV ever
created in one index space (dead ones stay as wrecks, so indices and agent
names never shift) and offers ``kill``, ``add_agent``, ``move_agent`` and a
mouse ``grab``/``drag_to``/``release`` between steps.

Physics constants (per UAV, plane units and seconds):

* mass 1, thrust ``THRUST`` = 12 along the chosen axis;
* linear damping: a coasting UAV keeps ``RETENTION`` = 35% of its velocity
  per 0.1 s, so motion stops within a few steps of "stay";
* top speed (terminal velocity under full thrust) ~= 1.27 unit/s, i.e.
  0.127 unit per 0.1 s step: crossing the 2-unit world takes about 16 steps;
  one step of thrust from rest, then "stay", moves a UAV about 0.126;
* ``SUBSTEPS`` = 5 solver substeps per env step so bodies do not tunnel.
"""

from __future__ import annotations

import numpy as np
import pymunk
import pymunk.batch as pmbatch

#: The paper's five actions (Section 2.1), in this index order.
ACTIONS = ("north", "west", "south", "east", "stay")
STAY = 4
#: Unit thrust direction of each discrete action.
ACTION_VECTORS = np.array([[0.0, 1.0], [-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 0.0]])

MASS = 1.0
THRUST = 12.0
RETENTION = 0.35  # velocity fraction kept per 0.1 s without thrust
SUBSTEPS = 5
UAV_TYPE = 1
WALL_TYPE = 2

_FORCE = pmbatch.BodyFields.FORCE
_STATE = pmbatch.BodyFields.POSITION | pmbatch.BodyFields.VELOCITY
_IDS = pmbatch.BodyFields.BODY_ID


def top_speed(dt: float = 0.1) -> float:
    """Terminal speed under full thrust for the solver's substep size."""
    h = dt / SUBSTEPS
    q = RETENTION ** (h / 0.1)
    return THRUST / MASS * h / (1.0 - q)


class World:
    """A pymunk space holding the UAVs of one scenario."""

    def __init__(self, bounds: tuple[float, float, float, float], body_radius: float, dt: float = 0.1) -> None:
        self.bounds = tuple(float(b) for b in bounds)
        self.body_radius = float(body_radius)
        self.dt = float(dt)
        self.space = pymunk.Space()  # default BASELINE solver, one thread
        self.space.damping = RETENTION ** (1.0 / 0.1)  # pymunk: fraction kept per second
        self.space.collision_slop = min(0.1 * self.body_radius, 0.01)
        self.space.iterations = 10
        self.bodies: list[pymunk.Body] = []
        self.shapes: list[pymunk.Circle] = []
        self.alive = np.zeros(0, dtype=bool)
        self._wrecks: dict[int, tuple[float, float]] = {}
        self._shape_index: dict[pymunk.Shape, int] = {}
        self._contacts: set[tuple[int, int]] = set()
        self._mouse_body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        self._mouse_joint: pymunk.PivotJoint | None = None
        self.grabbed: int | None = None
        # pymunk.batch reads and writes every body in the space's own order,
        # which changes when bodies come and go; _native maps it to our indices.
        self._native: np.ndarray | None = None
        self._live: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        self._state_buf = pmbatch.Buffer()
        self._force_buf = pmbatch.Buffer()
        self._add_walls()
        self.space.on_collision(UAV_TYPE, UAV_TYPE, pre_solve=self._on_contact)

    # -- construction ---------------------------------------------------
    def _add_walls(self) -> None:
        xmin, ymin, xmax, ymax = self.bounds
        r = 0.05 * max(xmax - xmin, ymax - ymin)
        corners = [(xmin - r, ymin - r), (xmax + r, ymin - r), (xmax + r, ymax + r), (xmin - r, ymax + r)]
        static = self.space.static_body
        for a, b in zip(corners, corners[1:] + corners[:1]):
            wall = pymunk.Segment(static, a, b, r)
            wall.collision_type = WALL_TYPE
            wall.elasticity = 0.0
            wall.friction = 0.0
            self.space.add(wall)

    def add_agent(self, pos: tuple[float, float]) -> int:
        """Create a UAV at ``pos`` (clamped inside the walls); returns its index."""
        body = pymunk.Body(MASS, pymunk.moment_for_circle(MASS, 0, self.body_radius))
        body.position = self._clamp(pos)
        shape = pymunk.Circle(body, self.body_radius)
        shape.collision_type = UAV_TYPE
        shape.elasticity = 0.0
        shape.friction = 0.0
        self.space.add(body, shape)
        idx = len(self.bodies)
        self.bodies.append(body)
        self.shapes.append(shape)
        self._shape_index[shape] = idx
        self.alive = np.append(self.alive, True)
        self._native = None
        self._live = None
        return idx

    def kill(self, idx: int) -> None:
        """Remove UAV ``idx`` from the physics; its last position stays as a wreck."""
        if not self.alive[idx]:
            return
        if self.grabbed == idx:
            self.release()
        body = self.bodies[idx]
        self._wrecks[idx] = (float(body.position.x), float(body.position.y))
        self.space.remove(body, self.shapes[idx])
        self.alive[idx] = False
        self._native = None
        self._live = None

    def revive(self, idx: int) -> bool:
        """Bring a dead UAV back at its wreck, at rest; False if it was alive."""
        if self.alive[idx]:
            return False
        body = self.bodies[idx]
        body.position = self._clamp(self._wrecks.pop(idx))
        body.velocity = (0.0, 0.0)
        self.space.add(body, self.shapes[idx])
        self.alive[idx] = True
        self._native = None
        self._live = None
        return True

    def move_agent(self, idx: int, pos: tuple[float, float]) -> None:
        """Teleport a live UAV and stop it."""
        if not self.alive[idx]:
            raise ValueError(f"uav_{idx} is dead")
        body = self.bodies[idx]
        body.position = self._clamp(pos)
        body.velocity = (0.0, 0.0)
        self.space.reindex_shapes_for_body(body)

    def _clamp(self, pos: tuple[float, float]) -> tuple[float, float]:
        xmin, ymin, xmax, ymax = self.bounds
        r = self.body_radius
        x = min(max(float(pos[0]), xmin + r), xmax - r)
        y = min(max(float(pos[1]), ymin + r), ymax - r)
        return (x, y)

    # -- mouse dragging ---------------------------------------------------
    def grab(self, idx: int, point: tuple[float, float]) -> None:
        """Attach UAV ``idx`` to a kinematic mouse body with a PivotJoint."""
        self.release()
        if not self.alive[idx]:
            return
        body = self.bodies[idx]
        self._mouse_body.position = tuple(point)
        joint = pymunk.PivotJoint(self._mouse_body, body, (0, 0), (0, 0))
        joint.max_force = 400.0 * MASS
        joint.error_bias = (1.0 - 0.3) ** 60
        self.space.add(joint)
        self._mouse_joint = joint
        self.grabbed = idx

    def drag_to(self, point: tuple[float, float]) -> None:
        """Move the mouse body; the grabbed UAV follows through the joint."""
        self._mouse_body.position = self._clamp(point)

    def release(self) -> None:
        if self._mouse_joint is not None:
            self.space.remove(self._mouse_joint)
        self._mouse_joint = None
        self.grabbed = None

    # -- stepping -----------------------------------------------------------
    def _on_contact(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data: object) -> None:
        a, b = arbiter.shapes
        i, j = self._shape_index[a], self._shape_index[b]
        self._contacts.add((i, j) if i < j else (j, i))

    def _native_order(self) -> np.ndarray:
        """For each record of pymunk's batch order, our UAV index (-1: not a UAV)."""
        if self._native is None:
            self._live = None
            buf = pmbatch.Buffer()
            pmbatch.get_space_bodies(self.space, _IDS, buf)
            ids = np.frombuffer(memoryview(buf.int_buf()).cast("B"), dtype=np.uintp)
            where = {b.id: i for i, b in enumerate(self.bodies)}
            self._native = np.array([where.get(int(k), -1) for k in ids], dtype=np.int64)
        return self._native

    def _live_order(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Index tables, rebuilt when bodies come or go: (live UAV indices ascending, their
        records in pymunk's batch order, records that are UAVs, those UAVs' indices, the
        force records (the force buffer's storage))."""
        if self._live is None:
            native = self._native_order()
            uav = native >= 0
            rec_of = np.full(len(self.bodies), -1, dtype=np.int64)
            rec_of[native[uav]] = np.flatnonzero(uav)
            live = np.flatnonzero(self.alive)
            records = np.zeros((len(native), 2))  # the static body and other non-UAVs keep 0
            self._force_buf.set_float_buf(records.ravel())
            self._live = (live, rec_of[live], np.flatnonzero(uav), native[uav], records)
        return self._live

    def step(self, thrust: np.ndarray) -> tuple[set[tuple[int, int]], tuple[np.ndarray, np.ndarray]]:
        """Advance one env step with ``thrust`` ((N_total, 2), in units of THRUST).

        pymunk clears a body's force after each ``space.step``, so the forces
        are written again (one batch call) before each of the ``SUBSTEPS``.
        A dead or grabbed UAV gets no thrust. Returns the UAV pairs that
        touched during the step (pymunk contacts) and ``live_records()`` as
        the step left them (read once, for the walls and for the caller).
        """
        self._contacts = set()
        forces = np.asarray(thrust, dtype=float) * THRUST
        forces[~self.alive] = 0.0
        if self.grabbed is not None:
            forces[self.grabbed] = 0.0
        _, _, uav_rec, uav_idx, records = self._live_order()
        records[uav_rec] = forces[uav_idx]  # one record per body in pymunk's order
        pushed = bool(np.count_nonzero(forces))
        for _ in range(SUBSTEPS):
            if pushed:
                pmbatch.set_space_bodies(self.space, _FORCE, self._force_buf)
            self.space.step(self.dt / SUBSTEPS)
        records = self.live_records()
        return self._contacts, self.live_records() if self._keep_inside(*records) else records

    def _keep_inside(self, live: np.ndarray, rec: np.ndarray) -> bool:
        """Put back inside the walls (stopped) any UAV whose centre a drag or a crowd pressed
        past the bounds (``rec``: the live UAVs' records); a UAV resting against a wall (pymunk
        lets it sink up to the collision slop, far less than its radius) is left alone.
        Returns whether any was moved."""
        xmin, ymin, xmax, ymax = self.bounds
        x, y = rec[:, 0], rec[:, 1]
        out = (x < xmin) | (x > xmax) | (y < ymin) | (y > ymax)
        moved = live[out].tolist()
        for idx in moved:
            body = self.bodies[idx]
            body.position = self._clamp(tuple(body.position))
            body.velocity = (0.0, 0.0)
            self.space.reindex_shapes_for_body(body)
        return bool(moved)

    # -- state ----------------------------------------------------------------
    @property
    def size(self) -> int:
        return len(self.bodies)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities, each (N_total, 2), read in one batch.

        Dead UAVs report their wreck position and zero velocity.
        """
        n = len(self.bodies)
        pos = np.empty((n, 2))
        vel = np.zeros((n, 2))
        if self._wrecks:
            for i, xy in self._wrecks.items():
                pos[i] = xy
        native = self._native_order()
        buf = self._state_buf
        buf.clear()
        pmbatch.get_space_bodies(self.space, _STATE, buf)
        rec = np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(-1, 4)
        uav = native >= 0
        idx = native[uav]
        pos[idx] = rec[uav, 0:2]
        vel[idx] = rec[uav, 2:4]
        return pos, vel

    def live_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(indices of the live UAVs ascending, their positions, their velocities), read in one batch.

        The same values as ``state()`` restricted to the live rows, without the wrecks.
        """
        live, rec = self.live_records()
        return live, rec[:, 0:2], rec[:, 2:4]

    def live_records(self) -> tuple[np.ndarray, np.ndarray]:
        """(indices of the live UAVs ascending, their (x, y, vx, vy) rows): ``live_state`` as one array."""
        live, rec_rows = self._live_order()[:2]
        buf = self._state_buf
        buf.clear()
        pmbatch.get_space_bodies(self.space, _STATE, buf)
        return live, np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(-1, 4)[rec_rows]

    def positions(self) -> np.ndarray:
        """(N_total, 2) positions; dead UAVs report their wreck position."""
        return self.state()[0]

    def velocities(self) -> np.ndarray:
        return self.state()[1]

    def nearest(self, point: tuple[float, float], max_dist: float) -> int | None:
        """Index of the live UAV closest to ``point`` within ``max_dist``."""
        live = np.flatnonzero(self.alive)
        if not len(live):
            return None
        d = np.hypot(*(self.positions()[live] - np.asarray(point, dtype=float)).T)
        k = int(np.argmin(d))
        return int(live[k]) if d[k] <= max_dist else None
