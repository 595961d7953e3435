"""The inspector: what one selected UAV knows and does.

On the field: its comm range, the neighbours its observation lists (the
neighbour block: offsets of up to 8 reachable UAVs, nearest first, as the
UAV sees them, so position noise or a blind fault shows), the target
sensor's sample points (filled where the observation says "inside the
target"), the centroid of its Voronoi cell on the target as its cell view
states it (a diamond; layout v8: what Lloyd's method steps it toward, among the group
it reaches), and Lloyd's goal for it when the policy has ``goals(env)``. In
the panel: its component, own and group coverage from the env's infos,
and the actor's action probabilities when the policy has ``weights(obs)``,
named by its ``action_labels()`` (a sixth step, toward the meeting point,
included) and marked "withheld" where its ``withheld(obs)`` says the actor
may not take that action at this step. Policies are used by duck typing:
the viewer never imports ``agents``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pygame

from ..core.observation import NEIGHBOURS, OBS_SLICES, sensor_offsets
from ..core.world import ACTIONS
from .hud import fit_line
from .sprites import panel_surface
from .theme import (
    BAR_BG,
    CELL_CENTROID,
    COMM_RANGE,
    PALETTE,
    SELECTED,
    SENSOR_IN,
    SENSOR_OUT,
    TEXT,
    TEXT_DIM,
    mix,
)


class Inspection:
    """What the inspector shows of UAV ``name`` at the current step (computed once per step)."""

    def __init__(self, env: Any, policy: Any, name: str) -> None:
        self.name = name
        idx = int(name[4:])
        self.index = idx
        obs = env.observe_all().get(name)
        self.alive = obs is not None
        pos = env.world.positions()[idx]
        self.pos = np.asarray(pos, dtype=float)
        self.comm_range = float(env.scenario.comm_range)
        self.body_radius = float(env.scenario.body_radius)
        self.radius = float(env.scenario.coverage_radius)
        self.neighbours = np.zeros((0, 2))
        self.sensor_points = np.zeros((0, 2))
        self.sensor_inside = np.zeros(0, dtype=bool)
        self.weights: np.ndarray | None = None
        self.labels: tuple[str, ...] = ACTIONS
        self.withheld = np.zeros(0, dtype=bool)
        self.goal: np.ndarray | None = None
        self.cell: np.ndarray | None = None  # its cell's centroid (shortened to CELL_REACH radii), where it has one
        self.cell_disks = 0.0  # its cell's area in disk areas
        self.info: dict[str, float] = dict(getattr(env, "_infos", {}).get(name, {}))
        self.panel: tuple[Any, pygame.Surface] | None = None  # the drawn panel, kept while nothing changes
        if obs is None:
            return
        block = np.asarray(obs[OBS_SLICES["neighbours"]], dtype=float).reshape(NEIGHBOURS, 5)
        seen = block[:, 4] > 0.5
        self.neighbours = self.pos + block[seen, 0:2]
        offsets = sensor_offsets(env.scenario.coverage_radius)
        self.sensor_points = self.pos + offsets
        self.sensor_inside = np.asarray(obs[OBS_SLICES["target_sensor"]], dtype=float) > 0.5
        squashed = float(obs[OBS_SLICES["cell_area"]][0])
        if squashed > 0:  # a / (1 + a) back to a
            self.cell_disks = squashed / (1.0 - squashed) if squashed < 1 else float("inf")
            self.cell = self.pos + self.radius * np.asarray(obs[OBS_SLICES["cell_centroid"]], dtype=float)
        if callable(getattr(policy, "weights", None)):
            row = np.asarray(obs)[None, :]
            self.weights = np.asarray(policy.weights(row), dtype=float)[0]
            named = getattr(policy, "action_labels", None)
            labels = tuple(named()) if callable(named) else ACTIONS
            # a policy that names fewer actions than it weighs gets numbers for the rest; zip drops any extra
            self.labels = labels + tuple(f"action {k}" for k in range(len(labels), len(self.weights)))
            barred = getattr(policy, "withheld", None)
            self.withheld = (
                np.asarray(barred(row), dtype=bool)[0] if callable(barred) else np.zeros(len(self.weights), dtype=bool)
            )
        if callable(getattr(policy, "goals", None)):
            goals, _ = policy.goals(env)
            rows = np.flatnonzero(np.asarray(env.live_index) == idx)
            if len(rows):
                self.goal = np.asarray(goals[rows[0]], dtype=float)

    def draw_field(self, r: Any, surface: pygame.Surface, shown: np.ndarray) -> None:
        """The selection on the field; ``shown`` are the drawn (interpolated) positions."""
        p = r.to_screen(shown[self.index])
        shift = shown[self.index] - self.pos  # draw what was observed at the step, where the body is drawn
        pygame.draw.circle(surface, SELECTED, p, max(3.5, self.body_radius * r.scale) + 5, 2)
        if not self.alive:
            return
        pygame.draw.circle(surface, mix(COMM_RANGE, SELECTED, 0.35), p, self.comm_range * r.scale, 1)
        for q in r.to_screen(self.neighbours + shift).tolist():
            pygame.draw.aaline(surface, SELECTED, p.tolist(), q)
            pygame.draw.circle(surface, SELECTED, q, 5, 1)
        for q, inside in zip(r.to_screen(self.sensor_points + shift).tolist(), self.sensor_inside.tolist()):
            if inside:
                pygame.draw.circle(surface, SENSOR_IN, q, 2.5)
            else:
                pygame.draw.circle(surface, SENSOR_OUT, q, 2.5, 1)
        if self.cell is not None:  # a diamond on its cell's centroid
            c = r.to_screen(self.cell + shift)
            pygame.draw.aaline(surface, CELL_CENTROID, p.tolist(), c.tolist())
            corners = [(c[0], c[1] - 7), (c[0] + 7, c[1]), (c[0], c[1] + 7), (c[0] - 7, c[1])]
            pygame.draw.polygon(surface, CELL_CENTROID, corners, 2)
        if self.goal is not None:
            g = r.to_screen(self.goal + shift)
            pygame.draw.aaline(surface, PALETTE[0], p.tolist(), g.tolist())
            pygame.draw.line(surface, PALETTE[0], (g[0] - 6, g[1] - 6), (g[0] + 6, g[1] + 6), 2)
            pygame.draw.line(surface, PALETTE[0], (g[0] - 6, g[1] + 6), (g[0] + 6, g[1] - 6), 2)

    def rows(self) -> list[tuple[str, str]]:
        """(label, value) lines of the panel."""
        if not self.alive:
            return [("state", "wrecked")]
        i = self.info
        out = [("position", f"{self.pos[0]:+.2f}, {self.pos[1]:+.2f}")]
        if i:
            out += [
                ("component", f"{int(i.get('component_size', 0))} UAVs of {int(i.get('components', 0))} comp."),
                ("own coverage", f"{100 * i.get('own_coverage', 0.0):.1f}%"),
                ("group coverage", f"{100 * i.get('coverage', 0.0):.1f}%"),
            ]
        out.append(("UAVs it sees", f"{len(self.neighbours)} reachable"))
        out.append(("sensor in target", f"{int(self.sensor_inside.sum())}/{len(self.sensor_inside)} points"))
        if self.cell is not None:
            off = np.hypot(*(self.cell - self.pos)) / self.radius
            out.append(("its cell", f"{self.cell_disks:.1f} disks, {off:.1f} r off"))
        if self.goal is not None:
            out.append(("Lloyd goal", f"{self.goal[0]:+.2f}, {self.goal[1]:+.2f}"))
        return out


def panel_height(r: Any, ins: Inspection, font: int) -> int:
    line = r.font(font).get_linesize() + 1
    bars = (len(ins.weights) * (line + 1) + line) if ins.weights is not None else 0
    return 2 * max(6, font // 2) + line + 2 + len(ins.rows()) * line + bars


def draw_panel(
    r: Any, surface: pygame.Surface, rect: pygame.Rect, ins: Inspection, policy_name: str, font: int
) -> None:
    """The inspector panel: the UAV's figures, then the actor's action probabilities as bars (drawn once per
    inspection, size and font, then blitted)."""
    key = (rect.size, policy_name, font)
    if ins.panel is None or ins.panel[0] != key:
        ins.panel = (key, _render_panel(r, rect, ins, policy_name, font))
    surface.blit(ins.panel[1], rect.topleft)


def _render_panel(r: Any, rect: pygame.Rect, ins: Inspection, policy_name: str, font: int) -> pygame.Surface:
    s = panel_surface(rect.size)
    pad = max(6, font // 2)
    line = r.font(font).get_linesize() + 1
    y = pad
    s.blit(r.text(f"{ins.name}  |  {policy_name}", font, TEXT, bold=True), (pad, y))
    y += line + 2
    rows = ins.rows()
    key_w = max(r.font(font).size(k)[0] for k, _ in rows) + pad
    for k, v in rows:
        s.blit(r.text(k, font, TEXT_DIM), (pad, y))
        value = fit_line(r, [v], rect.width - 2 * pad - key_w, font, TEXT)
        if value is not None:
            s.blit(value, (pad + key_w, y + (line - 1 - value.get_height()) // 2))
        y += line
    if ins.weights is not None:
        s.blit(r.text("action probabilities", font, TEXT_DIM), (pad, y))
        y += line
        name_w = max(r.font(font).size(a)[0] for a in ins.labels) + pad
        room = rect.width - 2 * pad - name_w - r.font(font).size("100%")[0] - 6
        best = int(np.argmax(ins.weights))
        for k, (a, p) in enumerate(zip(ins.labels, ins.weights.tolist())):
            if ins.withheld[k]:  # the actor may not take it here: say so rather than draw an empty bar
                s.blit(r.text(a, font, TEXT_DIM), (pad, y))
                note = fit_line(r, ["withheld: whole group"], rect.width - 2 * pad - name_w, font, TEXT_DIM)
                s.blit(note or r.text("withheld", font, TEXT_DIM), (pad + name_w, y))
                y += line + 1
                continue
            s.blit(r.text(a, font, TEXT), (pad, y))
            bar = pygame.Rect(pad + name_w, y + 3, max(1, room), line - 7)
            pygame.draw.rect(s, BAR_BG, bar)
            pygame.draw.rect(s, PALETTE[0] if k == best else PALETTE[1], (bar.x, bar.y, int(bar.width * p), bar.height))
            s.blit(r.text(f"{100 * p:.0f}%", font, TEXT_DIM), (bar.right + 4, y))
            y += line + 1
    return s
