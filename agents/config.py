"""The settings of a training run and their limits, checked before anything is built or written."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, fields

from sandbox.core.errors import UserError

from .checkpoint import MAX_EPISODES, MAX_LAYERS, MAX_WIDTH
from .targets import WIDE_MIXES

MAX_BUFFER = 10_000_000
MAX_AGENTS = 256
MAX_BATCH = 65_536
MAX_COUNT = 1_000_000  # demonstration episodes, BC steps, DAgger rounds and episodes, updates per step
#: the training envs' episode length, used to size the demonstration buffer
DEMO_STEPS = 150
#: the learners ``train --algo`` selects
ALGOS = ("maddpg", "mappo")
#: the random-target part of the mix: ``paper`` 4..max_agents UAVs of r 0.12, or one of the wide mixes
#: (2-32 UAVs, r 0.05-0.15; ``agents.targets.WIDE_MIXES``)
RANDOM_MIXES = ("paper", *WIDE_MIXES)
#: per-learner defaults that differ from the paper's MADDPG settings
ALGO_DEFAULTS: dict[str, dict[str, object]] = {
    "maddpg": {},
    "mappo": {"lr": 5e-4, "lr_final": 1e-4, "gamma": 0.99},
}


#: the largest Gaussian exploration spread of MAPPO (``--std-max``'s default; no cap in practice)
STD_MAX = 1.65


@dataclass
class TrainConfig:
    """Every knob of a run; the paper's settings (Section 3.2) are the defaults.

    Each field has a ``train`` option of the same name (``--lr-final`` for
    ``lr_final``), except ``snapshots``: the episodes after which an extra
    ``actor_epN.pt`` is kept.
    """

    scenarios: list[str] = field(default_factory=list)
    episodes: int = 10000
    seed: int = 0
    hidden: tuple[int, ...] = (64, 64)
    gamma: float = 0.95
    lr: float = 0.01
    batch_size: int = 1024
    tau: float = 0.01
    reward_scale: float = 0.01
    buffer_size: int = 100_000
    warmup: int = 10_000
    update_every: int = 100
    updates: int = 1
    max_agents: int = 8
    random_targets: float = 0.5
    failure_prob: float = 0.2
    add_prob: float = 0.0
    checkpoint_every: int = 250
    snapshots: tuple[int, ...] = (1000, 2000, 5000)
    lr_final: float = 0.001
    demo_episodes: int = 0
    teacher: str = "lloyd"
    bc_steps: int = 0
    bc_alpha: float = 0.0
    bc_lr: float = 0.003
    dagger_rounds: int = 0
    dagger_episodes: int = 30
    algo: str = "maddpg"
    random_mix: str = "paper"
    envs: int = 8
    epochs: int = 4
    minibatches: int = 4
    clip: float = 0.2
    gae_lambda: float = 0.95
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    eval_every: int = 0
    eval_episodes: int = 4
    reward: str = "eq9"
    pull: float = 10.0  # rendezvous's pull (agents.rewards.PULL)
    dist: str = "gaussian"
    actions: str = "soft5"  # agents.maddpg.ACTION_MODES
    std_max: float = STD_MAX
    warm_start: str = ""
    value_warmup: int = 0  # first episodes of a run in which only the value learns (the actor and its spread held)
    keep_links: bool = False  # the rollout flies the sampled thrust with its links kept (agents.links)
    compact_links: bool = False  # with keep_links: each link held within 3r as well (learned-compact's rule)
    collision_discount: float = 0.0  # Eq. 8's gamma_r in every training env (0: each scenario's own)
    collision_cost: float = 0.0  # subtracted from a UAV's training reward per collision pair it is in
    teacher_coef: float = 0.0  # MAPPO: weight of the squared gap to ``teacher``'s thrust where it labels (0: none)
    teacher_limit: float = 1.0  # the teacher labels the swarms whose limit (min(1, N pi r^2 / area)) is at least this
    anchor: str = ""  # MAPPO: a frozen actor file whose thrust the rows the teacher leaves are held to
    anchor_coef: float = 0.0  # weight of the squared gap to ``anchor``'s thrust (0: none)
    symmetric: bool = False  # MAPPO: the policy's mean thrust is the actor's, averaged over the square's symmetries

    @classmethod
    def for_algo(cls, algo: str, **kw: object) -> TrainConfig:
        """A config with ``algo``'s defaults for the options not given (``None`` counts as not given).

        MADDPG keeps the paper's settings; MAPPO takes PPO's usual learning
        rate (5e-4 decayed to 1e-4) and a longer horizon (gamma 0.99).
        """
        given = {k: v for k, v in kw.items() if v is not None}
        base = ALGO_DEFAULTS.get(algo, {})
        return cls(**{**base, **given, "algo": algo})  # type: ignore[arg-type]

    def demo_capacity(self) -> int:
        """Transitions the demonstration buffer holds (0: no imitation recipe)."""
        if not self.demo_episodes:
            return 0
        return (self.demo_episodes + self.dagger_rounds * self.dagger_episodes) * DEMO_STEPS

    def check(self) -> None:
        """Raise a one-line UserError naming the option of the first setting out of range."""
        from .maddpg import SLOT_FLOATS
        from .policies import POLICIES

        def opt(name: str) -> str:
            return "--" + name.replace("_", "-")

        ints = {
            "episodes": (1, MAX_EPISODES),
            "seed": (0, 2**32 - 1),
            "batch_size": (1, MAX_BATCH),
            "buffer_size": (1, MAX_BUFFER),
            "warmup": (0, MAX_BUFFER),
            "update_every": (1, MAX_COUNT),
            "updates": (1, 1000),
            "max_agents": (2, MAX_AGENTS),
            "checkpoint_every": (1, MAX_EPISODES),
            "demo_episodes": (0, MAX_COUNT),
            "bc_steps": (0, MAX_COUNT),
            "dagger_rounds": (0, MAX_COUNT),
            "dagger_episodes": (0, MAX_COUNT),
            "envs": (1, 1024),
            "epochs": (1, 100),
            "minibatches": (1, 4096),
            "eval_every": (0, MAX_EPISODES),
            "eval_episodes": (1, 1000),
            "value_warmup": (0, MAX_EPISODES),
        }
        for name, (lo, hi) in ints.items():
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
                raise UserError(f"{opt(name)}: must be an integer in {lo}..{hi}, got {v!r}")
        hidden = self.hidden
        if not 1 <= len(hidden) <= MAX_LAYERS or any(not 1 <= h <= MAX_WIDTH for h in hidden):
            raise UserError(f"--hidden: expected 1 to {MAX_LAYERS} layer widths in 1..{MAX_WIDTH}, got {list(hidden)}")
        ranges = {
            "gamma": (0.0, 1.0, True),
            "tau": (0.0, 1.0, False),
            "random_targets": (0.0, 1.0, True),
            "failure_prob": (0.0, 1.0, True),
            "add_prob": (0.0, 1.0, True),
            "clip": (0.0, 1.0, False),
            "gae_lambda": (0.0, 1.0, True),
        }
        for name, (lo, hi, closed) in ranges.items():
            v = getattr(self, name)
            ok = math.isfinite(v) and (lo <= v if closed else lo < v) and v <= hi
            if not ok:
                shown = f"[{lo:g}, {hi:g}]" if closed else f"({lo:g}, {hi:g}]"
                raise UserError(f"{opt(name)}: must be in {shown}, got {v}")
        for name in ("lr", "lr_final", "bc_lr", "reward_scale", "pull"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise UserError(f"{opt(name)}: must be a finite number above 0, got {v}")
        if not (math.isfinite(self.collision_discount) and 0.0 <= self.collision_discount <= 1.0):
            raise UserError(
                f"--collision-discount: must be in (0, 1], or 0 for each scenario's own, got {self.collision_discount}"
            )
        if self.collision_discount and self.algo != "mappo":
            raise UserError("--collision-discount: a training option of MAPPO's (--algo mappo)")
        if not (math.isfinite(self.collision_cost) and 0.0 <= self.collision_cost <= 100.0):
            raise UserError(f"--collision-cost: must be in [0, 100], got {self.collision_cost}")
        if self.collision_cost and self.algo != "mappo":
            raise UserError("--collision-cost: a training option of MAPPO's (--algo mappo)")
        if not (math.isfinite(self.teacher_coef) and 0.0 <= self.teacher_coef <= 100.0):
            raise UserError(f"--teacher-coef: must be in [0, 100], got {self.teacher_coef}")
        if self.teacher_coef and self.algo != "mappo":
            raise UserError("--teacher-coef: a training option of MAPPO's (--algo mappo); MADDPG's is --demo-episodes")
        if self.compact_links and not self.keep_links:
            raise UserError("--compact-links: holds the links --keep-links keeps; give --keep-links too")
        if not (math.isfinite(self.teacher_limit) and 0.0 < self.teacher_limit <= 1.0):
            raise UserError(f"--teacher-limit: must be in (0, 1], got {self.teacher_limit}")
        if self.teacher_limit != 1.0 and not self.teacher_coef:
            raise UserError("--teacher-limit: says which swarms --teacher labels, so it needs --teacher-coef above 0")
        if not (math.isfinite(self.anchor_coef) and 0.0 <= self.anchor_coef <= 100.0):
            raise UserError(f"--anchor-coef: must be in [0, 100], got {self.anchor_coef}")
        if bool(self.anchor_coef) != bool(self.anchor):
            raise UserError("--anchor-coef: needs --anchor ACTOR.pt, and --anchor needs --anchor-coef above 0")
        if self.anchor_coef and self.algo != "mappo":
            raise UserError("--anchor-coef: a training option of MAPPO's (--algo mappo)")
        if self.teacher_coef and self.teacher not in ("lloyd", "lloyd-fine"):
            raise UserError(f"--teacher: MAPPO's teacher is lloyd or lloyd-fine, got {self.teacher!r}")
        if not (math.isfinite(self.std_max) and 0.05 <= self.std_max <= STD_MAX):
            raise UserError(f"--std-max: must be in [0.05, {STD_MAX}], got {self.std_max}")
        for name in ("ent_coef", "vf_coef"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise UserError(f"{opt(name)}: must be a finite number of at least 0, got {v}")
        if self.algo not in ALGOS:
            raise UserError(f"--algo: unknown learner {self.algo!r} (choose from {', '.join(ALGOS)})")
        from .rewards import REWARDS

        if self.reward not in REWARDS:
            raise UserError(f"--reward: unknown reward {self.reward!r} (choose from {', '.join(REWARDS)})")
        if self.dist not in ("gaussian", "categorical"):
            raise UserError(f"--dist: unknown action distribution {self.dist!r} (choose from gaussian, categorical)")
        from .maddpg import ACTION_MODES

        if self.actions not in ACTION_MODES:
            raise UserError(f"--actions: unknown action set {self.actions!r} (choose from {', '.join(ACTION_MODES)})")
        if self.actions != "soft5" and (self.algo != "mappo" or self.dist != "gaussian"):
            raise UserError(f"--actions: {self.actions} is for --algo mappo with --dist gaussian")
        if self.symmetric and (self.algo != "mappo" or self.dist != "gaussian"):
            raise UserError(
                "--symmetric: averages the Gaussian policy's mean thrust, so it is for --algo mappo --dist gaussian"
            )
        if self.random_mix not in RANDOM_MIXES:
            raise UserError(f"--random-mix: unknown mix {self.random_mix!r} (choose from {', '.join(RANDOM_MIXES)})")
        if self.algo != "mappo" and self.eval_every:
            raise UserError("--eval-every: the periodic evaluation is MAPPO's (--algo mappo)")
        if self.algo != "mappo" and self.warm_start:
            raise UserError("--warm-start: starts MAPPO (--algo mappo) from a MAPPO run's train_state.pt or an actor")
        if self.value_warmup and (self.algo != "mappo" or self.value_warmup >= self.episodes):
            raise UserError(
                f"--value-warmup: {self.value_warmup} episodes of value-only updates need --algo mappo and "
                f"fewer than --episodes ({self.episodes})"
            )
        if self.algo == "mappo" and self.demo_episodes:
            raise UserError("--demo-episodes: the imitation recipe is MADDPG's; MAPPO learns from scratch only")
        if not (math.isfinite(self.bc_alpha) and self.bc_alpha >= 0):
            raise UserError(f"--bc-alpha: must be a finite number of at least 0, got {self.bc_alpha}")
        if self.teacher not in POLICIES:
            raise UserError(f"--teacher: unknown policy {self.teacher!r} (choose from {', '.join(POLICIES)})")
        need = (self.buffer_size + self.demo_capacity()) * self.max_agents * SLOT_FLOATS * 4
        have = _physical_memory()
        if have is not None and need > have // 2:
            raise UserError(
                f"--buffer-size: {self.buffer_size} transitions of {self.max_agents} UAVs (plus the demonstrations) "
                f"need {need / 2**30:.1f} GiB, more than half of this machine's {have / 2**30:.1f} GiB"
            )

    @classmethod
    def option_names(cls) -> list[str]:
        """The fields that are ``train`` options."""
        return [f.name for f in fields(cls) if f.name not in ("scenarios", "snapshots")]


def _physical_memory() -> int | None:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None
