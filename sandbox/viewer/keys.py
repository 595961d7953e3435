"""The app's keyboard: the help table and the key handler (every key the help lists, and only those)."""

from __future__ import annotations

from typing import Any

from .overlays import LAYER_KEYS

#: The help overlay: (keys, what they do), drawn in two aligned columns.
HELP: tuple[tuple[str, str], ...] = (
    ("left-drag", "move a UAV (it still collides)"),
    ("drag the target", "move the whole target; the swarm follows"),
    ("left-click", "inspect a UAV (click empty ground: stop)"),
    ("right-click", "kill the UAV under the cursor"),
    ("K", "kill the UAV under the cursor"),
    ("A", "add a UAV at the cursor"),
    ("Space", "pause / resume"),
    (". or Right", "one step forward (pauses)"),
    ("Left", "one step back (pauses)"),
    ("Home / End", "first / last step of the run"),
    ("timeline drag", "scrub; an edit at a past step forks the run"),
    ("+ / -", "simulation speed"),
    ("Z / X / C", "slow / normal / fast"),
    ("R", "reset the episode (same seed)"),
    ("[ / ]", "comm range down / up"),
    ("; / '", "coverage radius down / up"),
    ("PgUp / PgDn", "previous / next shipped scenario"),
    ("P", "cycle the policy"),
    ("L", "live plot panel"),
    ("E", "legend and layers panel"),
    *((k, f"layer: {label}") for k, _, label in LAYER_KEYS),
    ("S", "save a PNG screenshot"),
    ("Ctrl+S", "save the run (JSON; play --load opens it)"),
    ("G", "start / stop recording a GIF"),
    ("H or ?", "this help"),
    ("Esc or Q", "quit"),
)


def on_key(app: Any, ev: Any) -> None:
    """Do what key event ``ev`` asks of ``app``."""
    pg = app.pg
    key, ch = ev.key, getattr(ev, "unicode", "") or ""
    ctrl = bool(getattr(ev, "mod", 0) & pg.KMOD_CTRL)
    layer = {k: attr for k, attr, _ in LAYER_KEYS}
    if key in (pg.K_ESCAPE, pg.K_q) and not ctrl:
        app.running = False
    elif ctrl and key == pg.K_s:
        app.save_run()
    elif ch in ("h", "H", "?") or key == pg.K_h:
        app.toggle_help()
    elif key == pg.K_k:
        app.kill_under_cursor()
    elif key == pg.K_a:
        app.add_at_cursor()
    elif key == pg.K_r:
        app.reset_run()
    elif key == pg.K_SPACE:
        app.toggle_pause()
    elif ch == "." or key in (pg.K_PERIOD, pg.K_KP_PERIOD, pg.K_RIGHT):
        app.step_once()
    elif key == pg.K_LEFT:
        app.step_back()
    elif key == pg.K_HOME:
        app.request_seek(0)
    elif key == pg.K_END:
        app.request_seek(app.sb.length)
    elif ch == "+" or key in (pg.K_PLUS, pg.K_EQUALS, pg.K_KP_PLUS):
        app.nudge_speed(1)
    elif ch == "-" or key in (pg.K_MINUS, pg.K_KP_MINUS):
        app.nudge_speed(-1)
    elif key in (pg.K_z, pg.K_x, pg.K_c):
        app.set_speed({pg.K_z: 0.25, pg.K_x: 1.0, pg.K_c: 4.0}[key])
    elif key in (pg.K_LEFTBRACKET, pg.K_RIGHTBRACKET):
        app.change_range("comm_range", 1 if key == pg.K_RIGHTBRACKET else -1)
    elif key in (pg.K_SEMICOLON, pg.K_QUOTE):
        app.change_range("coverage_radius", 1 if key == pg.K_QUOTE else -1)
    elif key in (pg.K_PAGEUP, pg.K_PAGEDOWN):
        app.cycle_scenario(1 if key == pg.K_PAGEDOWN else -1)
    elif key == pg.K_p:
        app.cycle_policy()
    elif key == pg.K_l:
        app.toggle_plot()
    elif key == pg.K_e:
        app.toggle_legend()
    elif ch in layer:
        on = app.renderer.layers.toggle(layer[ch])
        app.say(f"{layer[ch]} layer {'on' if on else 'off'}", 60)
    elif key == pg.K_s:
        app.screenshot()
    elif key == pg.K_g:
        app.toggle_recording()
