"""``train --warm-start``: a MAPPO learner started from an earlier run's train state or from an actor file."""

from __future__ import annotations

from typing import Any

from sandbox.core.errors import UserError

from .config import TrainConfig


def warm_start(algo: Any, cfg: TrainConfig) -> dict[str, Any]:
    """What the checkpoints' ``meta`` records of ``cfg.warm_start``; its networks, widened to today's
    observation, to this run's action set and to its ``--hidden`` widths, go into ``algo`` unless it is None
    (a resumed run restores its own)."""
    from sandbox.core.env import OBS_SIZE

    from . import checkpoint
    from .mappo import WARM_PARTS, widen_actions, widen_hidden, widen_inputs

    path = cfg.warm_start
    if checkpoint.is_actor_file(path):
        return warm_start_actor(algo, cfg)
    st = checkpoint.read_train_state(path, checkpoint.MAPPO_KIND)
    learner = st["learner"]
    try:
        old = int(learner["actor"]["net.0.weight"].shape[1])
        if old > OBS_SIZE:
            raise ValueError(f"made for {old} observation values, the env has {OBS_SIZE}")
        if algo is not None:
            grown = widen_actions(widen_inputs(learner, old, OBS_SIZE), algo.actor.actions)
            algo.load_state(widen_hidden(grown, algo.state()), WARM_PARTS)
    except (KeyError, TypeError, ValueError, RuntimeError, IndexError) as exc:
        raise UserError(f"{path}: learner: does not fit this run's learner ({checkpoint._first_line(exc)})") from None
    cfg_then = st["config"]
    return {
        "from": str(path),
        "episodes": int(st["episode"]),
        "obs_size": old,
        "reward": cfg_then.get("reward"),
        "hidden": cfg_then.get("hidden"),
    }


def warm_start_actor(algo: Any, cfg: TrainConfig) -> dict[str, Any]:
    """:func:`warm_start` from an actor file: its weights go into ``algo``'s actor (same actions and
    widths; an actor of an earlier layout that today's appends values to gets zero weights on the appended
    inputs, as :func:`~agents.mappo.widen_inputs` gives a train state); the value, its normalisation and the
    spread stay fresh (``--value-warmup`` trains the value first). Returns what ``meta`` records: the file,
    its episodes and lineage's total, its reward."""
    from sandbox.core.env import OBS_SIZE

    from . import checkpoint
    from .mappo import zero_inputs

    actor, meta = checkpoint.load_actor(cfg.warm_start)
    if algo is not None:
        if actor.hidden != algo.actor.hidden or actor.actions != algo.actor.actions or actor.mode != algo.actor.mode:
            raise UserError(
                f"{cfg.warm_start}: hidden/action_mode: an actor of {list(actor.hidden)} flying {actor.mode} does "
                f"not fit this run's {list(algo.actor.hidden)} flying {algo.actor.mode} (--hidden, --actions)"
            )
        weights = dict(actor.state_dict())
        weights["net.0.weight"] = zero_inputs(weights["net.0.weight"], actor.obs_size, OBS_SIZE - actor.obs_size)
        algo.actor.load_state_dict(weights)
    lineage = meta.get("lineage") if isinstance(meta.get("lineage"), dict) else {}
    return {
        "from": str(cfg.warm_start),
        "episodes": meta.get("episodes"),
        "total_episodes": lineage.get("total_episodes"),
        "obs_size": actor.obs_size,
        "reward": meta.get("reward"),
        "hidden": list(actor.hidden),
        "actor_only": True,
    }
