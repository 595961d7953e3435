"""Regenerate docs/app-screenshot.png and the studio's docs/studio-*.png: drive the app headlessly with posted
events (clicks, drags, keys) and save what it drew.

SDL_VIDEODRIVER=dummy SDL_AUDIODRIVER=dummy .venv/bin/python docs/make_screenshot.py
"""

import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

from agents.policies import default_policy, make_policy  # noqa: E402
from sandbox.cli.args import with_faults  # noqa: E402
from sandbox.core.catalog import load  # noqa: E402
from sandbox.session import Session  # noqa: E402
from sandbox.viewer.app import App  # noqa: E402
from sandbox.viewer.render import pygame  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
STUDIO_SIZE = (1100, 760)
#: The studio shots' faults: a jam zone under the target's lower half, link dropout, wind over the left edge.
FAULTS = [
    "jam_zone:polygon=-0.55;-0.45/0.05;-0.45/0.05;0.0/-0.55;0.0,start=60",
    "link_dropout:p=0.08,start=60",
    "wind:force=0.25;0,polygon=-1;-0.6/-0.6;-0.6/-0.6;0.6/-1;0.6",
]

E = pygame.event.Event


def key(k: int, ch: str = "", mod: int = 0) -> pygame.event.Event:
    return E(pygame.KEYDOWN, key=k, unicode=ch, mod=mod)


def click(pos: tuple[float, float], button: int = 1) -> list[pygame.event.Event]:
    return [E(pygame.MOUSEBUTTONDOWN, pos=pos, button=button), E(pygame.MOUSEBUTTONUP, pos=pos, button=button)]


def at(app: App, p: np.ndarray) -> tuple[float, float]:
    return tuple(float(v) for v in app.renderer.to_screen(np.asarray(p)))


def save(app: App, name: str) -> None:
    app.toast = None  # the last key's message would cover the field
    app.run(frames=1)  # one more frame, so the last events' effects are drawn
    pygame.image.save(app.renderer.surface, str(DOCS / name))


def app_screenshot() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        session = Session.from_scenario(
            "freeform-ring-lake", policy=lambda env: make_policy(default_policy(), env), seed=2
        )
        app = App(session, size=(900, 700), out_dir=tmp)
        app.run(frames=360)  # about 6 s at 1x: the ring is covered
        pos = app.sb.positions()
        victim, dragged = 3, 6
        app.run(frames=1, script={0: click(at(app, pos[victim]), 3)})  # right-click kill
        start, goal = at(app, pos[dragged]), at(app, pos[dragged] * 1.9)
        script = {0: [E(pygame.MOUSEBUTTONDOWN, pos=start, button=1)]}  # grab uav_6 and drag it outwards
        for k in range(1, 21):
            p = tuple(np.add(start, np.subtract(goal, start) * k / 20))
            script[k] = [E(pygame.MOUSEMOTION, pos=p, rel=(0, 0), buttons=(1, 0, 0))]
        script[40] = [key(pygame.K_s, "s")]  # S: screenshot
        app.run(frames=41, script=script)
        app.close()
        shot = next(Path(tmp).glob("ddmdac-screenshot-*.png"))
        shutil.copyfile(shot, DOCS / "app-screenshot.png")


def studio_screenshots() -> None:
    """studio-overview (faults, inspector, plot, legend), studio-timeline (a fork at a past step),
    studio-lloyd (Voronoi cells and Lloyd's goal), studio-help."""
    scenario = with_faults(load("default"), FAULTS)
    with tempfile.TemporaryDirectory() as tmp:
        sb = Session(scenario, policy=lambda env: make_policy(default_policy(), env), seed=3)
        app = App(sb, size=STUDIO_SIZE, realtime=False, out_dir=tmp)
        app.steps_per_frame = 1
        app.run(frames=90)
        pos = app.sb.positions()
        app.run(frames=1, script={0: click(at(app, pos[2]), 3)})  # right-click: uav_2 fails at step 90
        app.run(frames=40)
        app.steps_per_frame = None
        app.run(frames=1, script={0: [key(pygame.K_SPACE, " ")]})
        pos = app.sb.positions()
        events = click(at(app, pos[5])) + [key(pygame.K_l, "l"), key(pygame.K_e, "e"), key(pygame.K_1, "1")]
        app.run(frames=1, script={0: events})  # inspect uav_5, open the plot and legend, comm range circles on
        save(app, "studio-overview.png")

        # scrub back to step 60 along the timeline, kill another UAV there: the run forks
        tl = app.studio.timeline
        x0, y = tl.x_of(app.sb.t, tl.span(app.sb)), tl.bar.centery
        x1 = tl.x_of(60, tl.span(app.sb))
        script = {0: [E(pygame.MOUSEBUTTONDOWN, pos=(x0, y), button=1)]}
        for k in range(1, 11):
            script[k] = [E(pygame.MOUSEMOTION, pos=(x0 + (x1 - x0) * k / 10, y), rel=(0, 0), buttons=(1, 0, 0))]
        script[11] = [E(pygame.MOUSEBUTTONUP, pos=(x1, y), button=1), key(pygame.K_e, "e"), key(pygame.K_1, "1")]
        app.run(frames=12, script=script)
        save(app, "studio-scrub.png")  # back at step 60: the branch ahead still plotted, dimmer
        pos = app.sb.positions()
        app.run(frames=1, script={0: click(at(app, pos[0]), 3)})  # a different failure at step 60: a fork
        app.run(frames=1, script={0: [key(pygame.K_RIGHT)] * 30})
        save(app, "studio-timeline.png")
        app.close()

        sb = Session.from_scenario("freeform-ring-lake", policy=lambda env: make_policy("lloyd", env), seed=2)
        app = App(sb, size=STUDIO_SIZE, realtime=False, out_dir=tmp)
        app.steps_per_frame = 1
        app.run(frames=60)
        app.steps_per_frame = None
        pos = app.sb.positions()
        events = [key(pygame.K_SPACE, " ")] + click(at(app, pos[4])) + [key(pygame.K_4, "4"), key(pygame.K_e, "e")]
        app.run(frames=1, script={0: events})  # Voronoi cells on, uav_4 inspected with its Lloyd goal
        save(app, "studio-lloyd.png")
        app.run(frames=1, script={0: [key(pygame.K_h, "h")]})
        save(app, "studio-help.png")
        app.close()


def main() -> None:
    app_screenshot()
    studio_screenshots()


if __name__ == "__main__":
    main()
