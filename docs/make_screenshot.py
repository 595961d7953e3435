"""Regenerate docs/app-screenshot.png: drive the app headlessly with scripted events and press S.

SDL_VIDEODRIVER=dummy SDL_AUDIODRIVER=dummy .venv/bin/python docs/make_screenshot.py
"""

import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

from agents.policies import make_policy  # noqa: E402
from sandbox.session import Session  # noqa: E402
from sandbox.viewer.app import App  # noqa: E402
from sandbox.viewer.render import pygame  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent

E = pygame.event.Event


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        session = Session.from_scenario("freeform-ring-lake", policy=lambda env: make_policy("learned", env), seed=2)
        app = App(session, size=(900, 700), out_dir=tmp)
        app.run(frames=360)  # about 6 s at 1x: the ring is covered
        pos = app.sb.positions()

        def at(p: np.ndarray) -> tuple[float, float]:
            return tuple(float(v) for v in app.renderer.to_screen(np.asarray(p)))

        victim, dragged = 3, 6
        app.run(frames=1, script={0: [E(pygame.MOUSEBUTTONDOWN, pos=at(pos[victim]), button=3)]})  # right-click kill
        start, goal = at(pos[dragged]), at(pos[dragged] * 1.9)
        script = {0: [E(pygame.MOUSEBUTTONDOWN, pos=start, button=1)]}  # grab uav_6 and drag it outwards
        for k in range(1, 21):
            p = tuple(np.add(start, np.subtract(goal, start) * k / 20))
            script[k] = [E(pygame.MOUSEMOTION, pos=p, rel=(0, 0), buttons=(1, 0, 0))]
        script[40] = [E(pygame.KEYDOWN, key=pygame.K_s, unicode="s", mod=0)]  # S: screenshot
        app.run(frames=41, script=script)
        app.close()
        shot = next(Path(tmp).glob("ddmdac-screenshot-*.png"))
        shutil.copyfile(shot, ROOT / "docs" / "app-screenshot.png")


if __name__ == "__main__":
    main()
