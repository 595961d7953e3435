"""The checkpoint formats: the actor file every policy user loads and the training state ``--resume`` reads.

Both are self-describing dicts of tensors and plain values, written
atomically (a temporary file beside the target, then a rename) and read
with ``torch.load(..., weights_only=True)``, so a file holding pickled code
is refused. Every problem found on loading is one :class:`UserError` line
naming the file and the field; sizes are checked before any module is
built, so a file describing a huge network is refused at once.

Actor file (``format`` "ddmdac-actor", ``format_version`` 1): ``obs_layout``,
``obs_size``, ``action_count``, ``action_mode``, ``hidden``, ``state_dict``,
``meta`` (a dict: training scenarios, config, figures).
"""

from __future__ import annotations

import json
import math
import os
import pickle
import signal
import zipfile
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import torch

from sandbox.core.env import OBS_LAYOUT_ID, OBS_SIZE
from sandbox.core.errors import UserError
from sandbox.files import atomic_write

from .maddpg import ACTION_MODES, Actor

ACTOR_FORMAT = "ddmdac-actor"
ACTOR_VERSION = 1
#: the widest and deepest hidden layers a checkpoint (or ``--hidden``) may describe
MAX_WIDTH = 4096
MAX_LAYERS = 8


def save(obj: Any, path: str | os.PathLike[str]) -> Path:
    """``torch.save`` to a temporary file beside ``path``, flushed to disk, then renamed over it."""

    def write(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            torch.save(obj, fh)
            fh.flush()
            os.fsync(fh.fileno())

    return atomic_write(path, write)


def _first_line(exc: BaseException) -> str:
    """An exception's first message line, short enough for a one-line error."""
    text = str(exc).strip()
    return (text.splitlines()[0] if text else type(exc).__name__)[:120]


def safe_load(path: str | os.PathLike[str], what: str = "checkpoint") -> Any:
    """``torch.load(..., weights_only=True)`` with one-line errors for missing, empty or foreign files."""
    path = Path(path)
    if not path.exists():
        raise UserError(f"{path}: {what} file does not exist")
    if not path.is_file():
        raise UserError(f"{path}: not a regular file, not a {what}")
    if path.stat().st_size == 0:
        raise UserError(f"{path}: empty file, not a {what}")
    try:
        return torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as exc:
        raise UserError(
            f"{path}: refused to load: the file holds Python objects, not just tensors ({_first_line(exc)})"
        ) from None
    except (RuntimeError, EOFError, zipfile.BadZipFile, ValueError, OSError, IndexError, KeyError, TypeError) as exc:
        raise UserError(f"{path}: truncated or not a torch {what} ({_first_line(exc)})") from None


def check_hidden(hidden: Any, where: str) -> tuple[int, ...]:
    """Hidden widths as a tuple: 1 to MAX_LAYERS integers in 1..MAX_WIDTH, else a UserError naming ``where``."""
    if not isinstance(hidden, (list, tuple)) or not 1 <= len(hidden) <= MAX_LAYERS:
        raise UserError(f"{where}: expected 1 to {MAX_LAYERS} layer widths, got {hidden!r}"[:200])
    for h in hidden:
        if isinstance(h, bool) or not isinstance(h, int) or not 1 <= h <= MAX_WIDTH:
            raise UserError(f"{where}: layer widths must be integers in 1..{MAX_WIDTH}, got {h!r}"[:200])
    return tuple(hidden)


def check_finite(tensors: dict[str, Any], where: str) -> None:
    """Every tensor in ``tensors`` (nested dicts and lists too) is finite, else a UserError naming ``where``."""

    def walk(obj: Any, key: str) -> None:
        if isinstance(obj, torch.Tensor):
            if obj.is_floating_point() and not bool(torch.isfinite(obj).all()):
                raise UserError(f"{where}: {key}: holds NaN or infinite values")
        elif isinstance(obj, dict):
            for k, v in obj.items():
                walk(v, f"{key}.{k}" if key else str(k))
        elif isinstance(obj, (list, tuple)):
            for i, v in enumerate(obj):
                walk(v, f"{key}[{i}]")

    walk(tensors, "")


def actor_checkpoint(actor: Actor, meta: dict[str, Any]) -> dict[str, Any]:
    """The self-describing dict stored for one actor."""
    return {
        "format": ACTOR_FORMAT,
        "format_version": ACTOR_VERSION,
        "obs_layout": OBS_LAYOUT_ID,
        "obs_size": actor.obs_size,
        "action_count": actor.actions,
        # five-way weights read as a thrust vector (soft_to_thrust); soft5+rally / soft5+meet add a sixth step
        "action_mode": actor.mode,
        "hidden": list(actor.hidden),
        "state_dict": {k: v.detach().clone() for k, v in actor.state_dict().items()},
        "meta": meta,
    }


def layout_size(layout: str) -> int | None:
    """The number of observation values an ``obs_layout`` id describes (``name=count`` pairs), or None."""
    _, _, fields = layout.partition(":")
    try:
        return sum(int(part.rpartition("=")[2]) for part in fields.split(","))
    except ValueError:
        return None


def layout_fits(saved: str, env_layout: str) -> bool:
    """Whether an actor saved for observations ``saved`` flies on ``env_layout``'s: the same layout, or
    an earlier one whose fields ``env_layout`` starts with (v3 appends the gap view to v2)."""
    if saved == env_layout:
        return True
    mine, theirs = saved.partition(":")[2].split(","), env_layout.partition(":")[2].split(",")
    return saved.startswith("ddmdac-obs-") and len(mine) < len(theirs) and theirs[: len(mine)] == mine


def _expected_shapes(obs_size: int, hidden: tuple[int, ...], actions: int) -> dict[str, tuple[int, ...]]:
    """The parameter shapes of ``Actor(obs_size, hidden, actions)``, computed without building it."""
    shapes: dict[str, tuple[int, ...]] = {}
    widths = (obs_size, *hidden, actions)
    for k in range(len(widths) - 1):
        shapes[f"net.{2 * k}.weight"] = (widths[k + 1], widths[k])
        shapes[f"net.{2 * k}.bias"] = (widths[k + 1],)
    return shapes


def load_actor(path: str | os.PathLike[str], obs_layout: str = OBS_LAYOUT_ID) -> tuple[Actor, dict[str, Any]]:
    """Load an actor checkpoint, checking it describes a finite network for the env's observation layout."""
    data = safe_load(path)
    if not isinstance(data, dict) or data.get("format") != ACTOR_FORMAT:
        raise UserError(f"{path}: format: not a DDMDAC actor checkpoint (expected format '{ACTOR_FORMAT}')")
    version = data.get("format_version")
    if version != ACTOR_VERSION:
        raise UserError(f"{path}: format_version: {version!r} is not supported (this build reads {ACTOR_VERSION})")
    saved = data.get("obs_layout")
    if not isinstance(saved, str) or not layout_fits(saved, obs_layout):
        raise UserError(
            f"{path}: obs_layout: the checkpoint expects observations '{saved}', the env produces '{obs_layout}'"
        )
    obs_size = data.get("obs_size")
    want_size = OBS_SIZE if saved == OBS_LAYOUT_ID else layout_size(saved)
    if isinstance(obs_size, bool) or not isinstance(obs_size, int) or obs_size != want_size:
        raise UserError(f"{path}: obs_size: {obs_size!r} disagrees with the observation layout ({want_size} values)")
    mode, actions = data.get("action_mode"), data.get("action_count")
    if mode not in ACTION_MODES:
        raise UserError(f"{path}: action_mode: {mode!r} is not one of {', '.join(ACTION_MODES)}"[:300])
    if isinstance(actions, bool) or actions != ACTION_MODES[mode]:
        raise UserError(f"{path}: action_count: {actions!r}, action mode {mode} has {ACTION_MODES[mode]} actions")
    hidden = check_hidden(data.get("hidden"), f"{path}: hidden")
    meta = data.get("meta", {})
    if not isinstance(meta, dict):
        raise UserError(f"{path}: meta: expected a dict, got {type(meta).__name__}")
    state = data.get("state_dict")
    if not isinstance(state, dict):
        raise UserError(f"{path}: state_dict: expected a dict of tensors, got {type(state).__name__}")
    want = _expected_shapes(obs_size, hidden, actions)
    if set(state) != set(want):
        raise UserError(f"{path}: state_dict: keys {sorted(state)[:6]} do not fit the described network")
    for key, shape in want.items():
        t = state[key]
        if not isinstance(t, torch.Tensor) or tuple(t.shape) != shape or not t.is_floating_point():
            got = tuple(t.shape) if isinstance(t, torch.Tensor) else type(t).__name__
            raise UserError(f"{path}: state_dict: {key}: expected a float tensor of shape {shape}, got {got}")
    check_finite(state, f"{path}: state_dict")
    actor = Actor(obs_size, hidden, actions, mode)
    actor.load_state_dict({k: v.float() for k, v in state.items()})
    actor.eval()
    return actor, dict(meta)


def is_actor_file(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` holds an actor checkpoint (format :data:`ACTOR_FORMAT`); a file that does not load is
    not one (the reader the caller falls back to names what is wrong with it)."""
    try:
        data = safe_load(path)
    except UserError:
        return False
    return isinstance(data, dict) and data.get("format") == ACTOR_FORMAT


def finite_number(value: Any, where: str) -> float:
    """``value`` as a float when it is a finite int or float, else a UserError naming ``where``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise UserError(f"{where}: expected a finite number, got {value!r}"[:200])
    return float(value)


# -- the training state: one file that is the consistent point --resume goes back to ------------------

STATE_FORMAT = "ddmdac-train-state"
STATE_VERSION = 2
#: what the state's ``learner`` entry holds: the plain MADDPG learner of agents/maddpg.py
LEARNER_KIND = "maddpg-shared-deepsets-critic"
#: the MAPPO learner of agents/mappo.py (shared actor, DeepSets value, value normalisation)
MAPPO_KIND = "mappo-shared-deepsets-value"
#: the columns of ``log.csv``, one row per episode; the rows live in the training state too
LOG_FIELDS = (
    "episode",
    "scenario",
    "agents",
    "mean_reward",
    "final_coverage",
    "total_coverage",
    "collisions",
    "components",
    "seconds",
)
#: the most episodes a run may have (also the cap of ``--episodes``)
MAX_EPISODES = 10_000_000


def read_train_state(path: str | os.PathLike[str], learner_kind: str = LEARNER_KIND) -> dict[str, Any]:
    """Load ``train_state.pt`` and check its structure; one UserError line per problem.

    Checked here: format and version, the learner kind, the episode counter
    (an integer in 0..MAX_EPISODES equal to the number of log rows), the log
    rows (the LOG_FIELDS columns, episodes 1..n in order), the config (a JSON
    object), the RNG states and finite network weights. Whether the state fits
    this run's settings (network sizes, buffer) is checked by the trainer.
    """
    import json

    where = str(path)
    st = safe_load(path, "training state")
    if not isinstance(st, dict) or st.get("format") != STATE_FORMAT:
        raise UserError(f"{where}: format: not a DDMDAC training state (expected format '{STATE_FORMAT}')")
    if st.get("format_version") != STATE_VERSION:
        raise UserError(
            f"{where}: format_version: {st.get('format_version')!r} is not supported (this build reads "
            f"{STATE_VERSION}); start a new run with --overwrite"
        )
    needed = ("config", "learner", "learner_kind", "episode", "log", "numpy_rng", "torch_rng")
    for key in needed + (("buffer",) if learner_kind == LEARNER_KIND else ()):
        if key not in st:
            raise UserError(f"{where}: {key}: missing")
    if st["learner_kind"] != learner_kind or not isinstance(st["learner"], dict):
        raise UserError(f"{where}: learner: {str(st['learner_kind'])[:60]!r} is not this trainer's {learner_kind!r}")
    try:
        config = json.loads(st["config"])
    except (TypeError, ValueError) as exc:
        raise UserError(f"{where}: config: not valid JSON ({_first_line(exc)})") from None
    if not isinstance(config, dict):
        raise UserError(f"{where}: config: expected a JSON object, got {type(config).__name__}")
    episode = st["episode"]
    if isinstance(episode, bool) or not isinstance(episode, int) or not 0 <= episode <= MAX_EPISODES:
        raise UserError(f"{where}: episode: must be an integer in 0..{MAX_EPISODES}, got {episode!r}"[:200])
    for key in ("total_steps", "elapsed", "cpu"):
        value = finite_number(st.get(key), f"{where}: {key}")
        if value < 0:
            raise UserError(f"{where}: {key}: must not be negative, got {value!r}")
    log = st["log"]
    if not isinstance(log, list) or len(log) != episode:
        n = len(log) if isinstance(log, list) else type(log).__name__
        raise UserError(f"{where}: log: expected {episode} rows (one per episode), got {n}")
    for i, row in enumerate(log):
        if not isinstance(row, dict) or tuple(row) != LOG_FIELDS:
            raise UserError(f"{where}: log: row {i + 1} does not have the columns {', '.join(LOG_FIELDS)}")
        if row["episode"] != i + 1:
            raise UserError(f"{where}: log: row {i + 1} is numbered episode {row['episode']!r}"[:200])
    try:
        rng_state = json.loads(st["numpy_rng"])
        import numpy as np

        np.random.default_rng().bit_generator.state = rng_state
    except (TypeError, ValueError, KeyError) as exc:
        raise UserError(f"{where}: numpy_rng: not a numpy generator state ({_first_line(exc)})") from None
    st["numpy_rng"] = rng_state
    torch_rng = st["torch_rng"]
    if not isinstance(torch_rng, torch.Tensor) or torch_rng.dtype != torch.uint8 or torch_rng.shape != (5056,):
        raise UserError(f"{where}: torch_rng: not a torch CPU generator state")
    check_finite(st["learner"], f"{where}: learner")
    st["config"] = config
    return st


def annotate(src: str | os.PathLike[str], dst: str | os.PathLike[str], extra: dict[str, Any]) -> Path:
    """Copy the actor checkpoint ``src`` to ``dst`` with ``extra`` merged into its ``meta`` (e.g. eval figures).

    The actor is checked as :func:`load_actor` checks it; weights and the observation layout it was saved
    for are copied unchanged (an actor of an earlier layout stays one).
    """
    _, meta = load_actor(src)
    data = safe_load(src)
    return save({**data, "meta": {**meta, **extra}}, dst)


#: stop signals a process took before a training loop's handlers were in place (a ``reproduce`` pool
#: worker records them here between runs); the next loop starts with them caught
EARLY_SIGNALS: list[int] = []


def catch_stop_signals() -> tuple[list[int], dict[int, Any]]:
    """SIGINT and SIGTERM append their number to the list the loop checks at the end of an episode
    (it then saves and stops); a second signal stops at once, the last checkpoint stays. Returns
    (that list, the handlers to put back); outside the main thread signals keep their handlers."""
    caught: list[int] = EARLY_SIGNALS[:]
    EARLY_SIGNALS.clear()

    def on_signal(signum: int, frame: Any) -> None:
        if caught:
            raise KeyboardInterrupt
        caught.append(signum)

    try:
        return caught, {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:
        return caught, {}


def check_resumable(st: dict[str, Any], cfg: Any, keys: Sequence[str], state_path: Path, out: Path) -> None:
    """A saved run continues only with the sizes it was made with (``keys`` of its config), and
    only when it has not already run past the episodes asked for; else one UserError line."""
    asked_cfg = json.loads(json.dumps(asdict(cfg)))
    for key in keys:
        saved, asked = st["config"].get(key), asked_cfg[key]
        if np.atleast_1d(saved).tolist() != np.atleast_1d(asked).tolist():
            raise UserError(f"{state_path}: {key}: the saved run used {saved!r}, this run asks for {asked!r}")
    if st["episode"] > cfg.episodes:
        raise UserError(f"--episodes: the run in {str(out)!r} already has {st['episode']} episodes")
