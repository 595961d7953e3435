"""Faults and layers on the field: failed links dashed, jam and wind zones, the fault line, layer toggles."""

import numpy as np
import pytest

from sandbox.cli.args import with_faults
from sandbox.core.catalog import load
from sandbox.viewer import hud
from sandbox.viewer.overlays import draw_dashed, studio_state, voronoi_cells
from sandbox.viewer.render import Renderer, pygame, surface_to_array
from sandbox.viewer.theme import FAILED_LINK, SHADES
from tests.helpers import session

JAM = "jam_zone:polygon=-0.9;-0.9/-0.5;-0.9/-0.5;-0.5/-0.9;-0.5"


def faulty(*specs, steps=3):
    sb = session("default", policy="idle")
    sb2 = type(sb)(with_faults(load("default"), list(specs)), policy=lambda env: sb.policy, seed=0)
    sb2.run(steps)
    return sb2


def near(frame, colour, tol=40):
    return np.abs(frame.astype(int) - np.array(colour)).sum(axis=2) < tol


def test_state_carries_failed_links_zones_and_active_fault_lines():
    sb = faulty("link_dropout:p=1", JAM + ",start=100")
    st = studio_state(sb.env)
    assert len(st["failed_links"]) == len(sb.env.failed_links) > 0
    assert len(st["edges"]) == 0  # every link failed: none left in the graph
    assert [z["kind"] for z in st["fault_zones"]] == ["jam_zone"] and not st["fault_zones"][0]["active"]
    assert st["fault_lines"] == ["link_dropout(p=1)"]  # the jam zone starts at step 100


def test_failed_links_are_drawn_dashed_and_hidden_with_the_links_layer():
    sb = faulty("link_dropout:p=1")
    st = studio_state(sb.env)
    r = Renderer(sb.scenario.bounds, size=(480, 480))
    r.draw(r.surface, st)
    field = r.field_rect
    on = near(surface_to_array(r.surface), FAILED_LINK, 30)
    on[:, :] &= False | np.pad(
        np.ones((field.height, field.width), bool), ((field.y, 480 - field.bottom), (field.x, 480 - field.right))
    )
    a, b = st["failed_links"][0]
    pa, pb = r.to_screen(st["positions"][[a, b]])
    xs = np.linspace(pa[0], pb[0], 60).round().astype(int)
    ys = np.linspace(pa[1], pb[1], 60).round().astype(int)
    hits = on[ys, xs] | on[ys + 1, xs] | on[ys - 1, xs]
    assert 0.2 < hits.mean() < 0.8  # dashes and gaps along the link
    r.layers.links = False
    r.draw(r.surface, st)
    off = near(surface_to_array(r.surface), FAILED_LINK, 30)[field.top : field.bottom, field.left : field.right]
    assert off.sum() == 0 < on.sum()


def test_dash_pattern_leaves_gaps():
    s = pygame.Surface((100, 10))
    s.fill((0, 0, 0))
    draw_dashed(s, (255, 255, 255), (0, 5), (99, 5), dash=5.0)
    row = surface_to_array(s)[5, :, 0] > 128
    assert 0.4 < row.mean() <= 0.65


@pytest.mark.parametrize("active", [True, False])
def test_jam_zone_is_shaded_brighter_while_active(active):
    sb = faulty(JAM + ("" if active else ",start=100"))
    st = studio_state(sb.env)
    r = Renderer(sb.scenario.bounds, size=(400, 400))
    r.draw(r.surface, st)
    frame = surface_to_array(r.surface).astype(int)
    inside = r.to_screen(np.array([-0.7, -0.7])).astype(int)
    outside = r.to_screen(np.array([-0.3, -0.95])).astype(int)
    red_in = frame[inside[1] - 3 : inside[1] + 3, inside[0] - 3 : inside[0] + 3, 0].mean()
    red_out = frame[outside[1], outside[0], 0]
    assert red_in > red_out + (40 if active else 10)


def test_wind_zone_is_outlined_with_an_arrow():
    sb = faulty("wind:force=0.5;0,polygon=0.3;-0.9/0.9;-0.9/0.9;-0.3/0.3;-0.3")
    st = studio_state(sb.env)
    assert st["fault_zones"][0]["kind"] == "wind" and st["fault_zones"][0]["force"] == (0.5, 0.0)
    r = Renderer(sb.scenario.bounds, size=(400, 400))
    r.draw(r.surface, st)
    frame = surface_to_array(r.surface).astype(int)
    c = r.to_screen(np.array([0.6, -0.6])).astype(int)
    blue = frame[c[1] - 2 : c[1] + 3, c[0] - 20 : c[0] + 20]
    assert (blue[:, :, 2] > 200).any()  # the arrow through the zone's centre


def test_footer_lists_active_faults_and_counts_those_that_do_not_fit():
    r = Renderer((-1, -1, 1, 1), size=(480, 480))
    surf = pygame.Surface((480, 480))
    lines = [f"link_dropout(p=0.{k})" for k in range(1, 9)]
    hud.draw_footer(r, surf, "a title", "", faults=lines)
    strip = surface_to_array(surf)[480 - r.hud.bottom :]
    assert near(strip, FAILED_LINK, 120).any()
    line = hud._fault_line(r, lines, 300, r.hud.small)
    assert line is not None and line.get_width() <= 300
    assert hud._fault_line(r, lines[:1], 2000, r.hud.small).get_width() < line.get_width() + 2000


def test_shading_layer_off_leaves_the_target_unshaded():
    sb = session("default", policy="lloyd")
    sb.run(40)
    st = studio_state(sb.env)
    r = Renderer(sb.scenario.bounds, size=(400, 400))

    def shaded() -> int:
        r.draw(r.surface, st)
        frame = surface_to_array(r.surface)
        return int(sum(near(frame, c, 6).sum() for c in SHADES))

    assert shaded() > 500
    r.layers.shading = False
    assert shaded() < 50  # a few anti-aliased edge pixels of other layers may fall near a shade


def test_voronoi_cells_tile_the_target():
    sb = session("default", policy="idle")
    st = studio_state(sb.env)
    pos = st["positions"][st["live_index"]]
    cells = voronoi_cells(pos, st["target"])
    import shapely

    area = sum(shapely.Polygon(c).area for c in cells)
    assert 1 <= len(cells) <= len(pos) + 4 and area == pytest.approx(st["target"].area, rel=1e-6)
