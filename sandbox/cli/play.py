"""``play``: the interactive sandbox; without a display, the demo is written as a GIF instead."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..core.catalog import load
from ..core.errors import UserError
from .args import add_fault_args, add_policy_args, check_writable, parse_size, policy_factory, with_faults, with_kills

if TYPE_CHECKING:
    from ..session import Session


#: What ``python main.py`` records when there is no display: UAVs fail and the survivors re-form.
SIGNATURE = "failure-drill"


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("scenario", nargs="?", default=None, help="scenario file or shipped name (default: default)")
    add_policy_args(p)
    p.add_argument("--seed", type=int, default=0)
    add_fault_args(p)
    p.add_argument(
        "--load",
        default=None,
        metavar="RUN.json",
        help="open a saved run (Ctrl+S in the app writes one) at its last step; the timeline scrubs through it",
    )
    p.add_argument(
        "--compare", default=None, metavar="P1,P2",
        help="these policies side by side in one window, same seed and events (a kill or add goes to all)",
    )  # fmt: skip
    p.add_argument("--size", default="800x800", metavar="WxH", help="initial window size (default 800x800)")
    p.add_argument("--out-dir", default=".", metavar="DIR", help="where S and G save screenshots and GIFs")
    p.add_argument(
        "--demo-gif",
        default="ddmdac-demo.gif",
        metavar="FILE",
        help="where to write the demo GIF when no display can be opened",
    )


def display_problem() -> str | None:
    """Why no real window can be opened, or None if one can."""
    if (
        sys.platform.startswith("linux")
        and not os.environ.get("SDL_VIDEODRIVER")
        and not os.environ.get("DISPLAY")
        and not os.environ.get("WAYLAND_DISPLAY")
    ):
        return "neither DISPLAY nor WAYLAND_DISPLAY is set"  # no need to let SDL probe (and complain)
    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    import pygame

    try:
        pygame.display.init()
    except pygame.error as exc:
        return str(exc) or "SDL could not start a video driver"
    driver = pygame.display.get_driver()
    if driver in ("dummy", "offscreen"):
        pygame.display.quit()
        return f"SDL video driver is {driver!r}"
    return None


def policy_menu(first: str, actor: str | None, seed: int) -> dict:
    """What P cycles through: the chosen policy first, then every other available one."""
    from agents.policies import actor_for, available_policies

    names = [first] + [n for n in available_policies() if n != first]
    return {n: policy_factory(n, actor_for(n, actor), seed=seed) for n in names}


def load_run(path: str, actor: str | None, seed: int) -> Session:
    """The saved run at ``path`` (``Session.load``), each policy it names built as ``--policy`` builds it."""
    from agents.policies import actor_for

    from ..session import Session

    if not Path(path).is_file():
        raise UserError(f"--load: {path!r} is not a file")
    return Session.load(path, policies=lambda n: policy_factory(n, actor_for(n, actor), seed=seed))


def run(args: argparse.Namespace) -> int:
    from agents.policies import default_policy

    from ..session import Session

    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    if args.load is not None and (args.scenario is not None or args.kill or args.fault):
        raise UserError("--load: a saved run brings its own scenario and events; drop SCENARIO, --kill and --fault")
    scenario = with_faults(with_kills(load(args.scenario), args.kill), args.fault)
    size = parse_size(args.size)
    out_dir = Path(args.out_dir)
    if not out_dir.is_dir():
        raise UserError(f"--out-dir: {str(out_dir)!r} is not a folder")
    name = args.policy or default_policy()
    first = policy_factory(name, args.actor, seed=args.seed)
    loaded = load_run(args.load, args.actor, args.seed) if args.load is not None else None
    compared = _compare(args, scenario) if args.compare is not None else None
    problem = display_problem()
    if problem is not None:
        out = check_writable(args.demo_gif, "--demo-gif")
        print(f"no display available ({problem}); writing the demo to {out} instead", flush=True)
        from ..viewer.render import headless

        headless()
        from ..viewer.media import DEFAULT_FPS, DEFAULT_SIZE, check_budget, story_frames
        from .gif import write_media

        if loaded is not None:  # the saved run, drawn again step by step
            from ..viewer.media import replay_frames

            check_budget(loaded.length + 1, DEFAULT_SIZE, "--demo-gif")
            frames = replay_frames(loaded, loaded.length, progress=False)
        else:  # the tool's signature: a failure and the re-formation, told on the frames
            if args.scenario is None:
                scenario = with_faults(with_kills(load(SIGNATURE), args.kill), args.fault)
            check_budget(scenario.max_steps + 1, DEFAULT_SIZE, "--demo-gif")
            sb = Session(scenario, policy=first, seed=args.seed)
            frames = story_frames(sb, scenario.max_steps, DEFAULT_SIZE)
        write_media(out, frames, DEFAULT_FPS, "--demo-gif")
        return 0
    if compared is not None:
        from ..viewer.compare import CompareApp

        sessions, labels = compared
        w, h = size
        app = CompareApp(sessions, labels, panel=(w // len(sessions), h))
        app.run()
        return 0
    from ..viewer.app import App

    if loaded is not None:
        session, name = loaded, loaded.policy_name
    else:
        session = Session(scenario, policy=first, seed=args.seed, reward_path="exact")
    app = App(session, policies=policy_menu(name, args.actor, args.seed), size=size, out_dir=out_dir)
    try:
        app.run()
    finally:
        app.close()
    return 0


def _compare(args: argparse.Namespace, scenario: Any) -> tuple[list[Session], list[str]]:
    """The sessions of ``--compare``: one per policy, same scenario, seed and events."""
    from agents.policies import actor_for

    from ..session import Session

    names = [n.strip() for n in args.compare.split(",") if n.strip()]
    if not 2 <= len(names) <= 4 or len(set(names)) != len(names):
        raise UserError(f"--compare: name 2 to 4 different policies, got {args.compare!r}")
    if args.load is not None:
        raise UserError("--compare: cannot be combined with --load")
    makers = [policy_factory(n, actor_for(n, args.actor), seed=args.seed) for n in names]
    return [Session(scenario, policy=m, seed=args.seed) for m in makers], names
