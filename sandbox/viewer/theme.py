"""The viewer's colours: one dark theme shared by the field, the HUD and the GIF palette."""

from __future__ import annotations

from collections.abc import Sequence

Color = tuple[int, int, int]

BACKGROUND: Color = (17, 21, 29)
WORLD: Color = (26, 32, 43)
GRID: Color = (35, 43, 57)
WORLD_EDGE: Color = (58, 70, 90)
TARGET: Color = (44, 62, 80)
TARGET_EDGE: Color = (124, 152, 182)
HOLE: Color = (20, 38, 58)
HOLE_EDGE: Color = (70, 110, 150)
HUD_BG: Color = (12, 15, 21)
TEXT: Color = (226, 232, 240)
TEXT_DIM: Color = (140, 152, 170)
WRECK: Color = (235, 87, 87)
OUTLINE: Color = (10, 12, 16)
WRECK_DISK: Color = (60, 30, 34)
BAR_BG: Color = (40, 46, 58)
#: Component colours; the largest component (the one "connected coverage"
#: counts) always gets the first one.
PALETTE: tuple[Color, ...] = (
    (255, 196, 61),  # amber
    (77, 171, 247),  # sky
    (255, 120, 117),  # coral
    (105, 219, 124),  # green
    (204, 121, 232),  # violet
    (56, 217, 200),  # teal
    (255, 159, 67),  # orange
    (240, 101, 149),  # pink
    (170, 150, 250),  # lavender
    (180, 220, 60),  # lime
)
FAILED_LINK: Color = (255, 64, 64)  # a link that failed this step, drawn dashed (red: no component has it)
JAM: Color = (190, 60, 70)  # jam zone fill
JAM_EDGE: Color = (255, 120, 117)
WIND: Color = (56, 140, 200)  # wind zone fill
WIND_EDGE: Color = (120, 200, 255)
VORONOI: Color = (150, 160, 190)  # Lloyd's cells
COMM_RANGE: Color = (96, 110, 140)  # comm range circles
SELECTED: Color = (255, 255, 255)  # the inspected UAV
SENSOR_IN: Color = (105, 219, 124)  # a target-sensor sample point inside the target
SENSOR_OUT: Color = (120, 128, 145)
CELL_CENTROID: Color = (140, 235, 255)  # the inspected UAV's cell centroid, as its observation states it
PANEL_BG = (10, 13, 19, 225)
SHADE_MIX = 0.42  # how much of the component colour tints a covered pixel


def mix(a: Sequence[int], b: Sequence[int], t: float) -> Color:
    """Linear blend ``a*(1-t) + b*t`` of two RGB colours."""
    return tuple(int(round(x * (1 - t) + y * t)) for x, y in zip(a, b))  # type: ignore[return-value]


SHADES = tuple(mix(TARGET, c, SHADE_MIX) for c in PALETTE)  # covered target, per component
RINGS = tuple(mix(WORLD, c, 0.55) for c in PALETTE)  # coverage circle outlines
LINKS = tuple(mix(WORLD, c, 0.7) for c in PALETTE)  # comm links
LABEL = mix(TEXT, BACKGROUND, 0.15)


def theme_colours() -> list[Color]:
    """Every flat colour the renderer paints (bodies, shades, links, wrecks, text), for a GIF palette."""
    bodies = [mix(c, (255, 255, 255), 0.55) for c in PALETTE]
    flat = [BACKGROUND, WORLD, GRID, WORLD_EDGE, TARGET, TARGET_EDGE, HOLE, HOLE_EDGE, HUD_BG, TEXT, TEXT_DIM]
    flat += [WRECK, WRECK_DISK, OUTLINE, LABEL, BAR_BG, FAILED_LINK, JAM_EDGE, WIND_EDGE, VORONOI, COMM_RANGE]
    return list(dict.fromkeys([*flat, *PALETTE, *bodies, *SHADES, *RINGS, *LINKS]))
