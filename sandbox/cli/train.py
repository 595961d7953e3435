"""``train``: train an actor on one or more scenarios (``agents.train.train``).

Exit status 0 when the run is complete, 2 on a bad setting, a folder that
holds another run, a damaged training state or a diverging loss, 130 or
143 after SIGINT or SIGTERM (the run is saved and ``--resume`` continues it).
"""

from __future__ import annotations

import argparse
from pathlib import Path

RESUME_HELP = (
    "continue the run in OUT from OUT/train_state.pt; with the same options the result equals an "
    "uninterrupted run (networks, optimizers, replay buffers and random generators are saved; the log's "
    "seconds column is wall time and differs)"
)


def configure(p: argparse.ArgumentParser) -> None:
    from agents.config import ALGOS, RANDOM_MIXES, TrainConfig
    from agents.maddpg import ACTION_MODES
    from agents.rewards import REWARDS

    d = TrainConfig()
    p.add_argument("scenarios", nargs="*", metavar="SCENARIO", help="scenario files or shipped names to mix")
    p.add_argument("--episodes", type=int, default=d.episodes)
    p.add_argument("--out", type=Path, default=None, help="output folder (train_state.pt, actor.pt, log.csv, curve)")
    p.add_argument("--seed", type=int, default=d.seed, help="seed of the run (>= 0)")
    p.add_argument("--resume", action="store_true", help=RESUME_HELP)
    p.add_argument("--overwrite", action="store_true", help="replace the run OUT already holds")
    p.add_argument("--batch-size", type=int, default=d.batch_size)
    p.add_argument(
        "--algo",
        choices=ALGOS,
        default=d.algo,
        help="learner: maddpg (the paper's, default) or mappo (on-policy, from scratch; --resume works for both)",
    )
    p.add_argument("--lr", type=float, default=None, help="learning rate at the start (maddpg 0.01, mappo 5e-4)")
    p.add_argument("--lr-final", type=float, default=None, help="learning rate at the end (maddpg 0.001, mappo 1e-4)")
    p.add_argument("--gamma", type=float, default=None, help="discount factor in [0, 1] (maddpg 0.95, mappo 0.99)")
    p.add_argument("--hidden", type=int, nargs="+", default=list(d.hidden), help="hidden layer widths, 1..4096")
    p.add_argument("--tau", type=float, default=d.tau, help="soft target update rate in (0, 1]")
    p.add_argument("--buffer-size", type=int, default=d.buffer_size, help="replay buffer transitions (<= 10M)")
    p.add_argument("--warmup", type=int, default=d.warmup, help="transitions collected before updates start")
    p.add_argument("--update-every", type=int, default=d.update_every, help="env steps between updates")
    p.add_argument("--updates", type=int, default=d.updates, help="gradient steps per update")
    p.add_argument("--reward-scale", type=float, default=d.reward_scale)
    p.add_argument(
        "--random-targets",
        type=float,
        default=d.random_targets,
        help="fraction of episodes on a random free-form target (default 0.5)",
    )
    p.add_argument(
        "--failure-prob",
        type=float,
        default=d.failure_prob,
        help="fraction of episodes in which some UAVs are killed mid-run",
    )
    p.add_argument(
        "--add-prob",
        type=float,
        default=d.add_prob,
        help="fraction of episodes in which 1-4 UAVs join mid-run at random places (default 0)",
    )
    p.add_argument("--max-agents", type=int, default=d.max_agents, help="UAV slots of the critic, 2..256")
    p.add_argument(
        "--checkpoint-every",
        type=int,
        default=d.checkpoint_every,
        help="episodes between checkpoints (besides the end of every tenth of the run and SIGINT/SIGTERM)",
    )
    p.add_argument(
        "--demo-episodes",
        type=int,
        default=d.demo_episodes,
        help="teacher episodes that seed the replay buffer (0: plain MADDPG)",
    )
    p.add_argument(
        "--teacher",
        default=d.teacher,
        help="policy that plays the demonstrations, or labels MAPPO's states with --teacher-coef (default lloyd)",
    )
    p.add_argument("--bc-steps", type=int, default=d.bc_steps, help="behaviour-cloning warm-start steps")
    p.add_argument(
        "--bc-alpha",
        type=float,
        default=d.bc_alpha,
        help="weight of Q against the BC term in the actor loss (0: no BC term)",
    )
    p.add_argument("--bc-lr", type=float, default=d.bc_lr, help="learning rate of the warm start")
    p.add_argument(
        "--dagger-rounds",
        type=int,
        default=d.dagger_rounds,
        help="rounds in which the teacher labels the warm-started actor's own states",
    )
    p.add_argument("--dagger-episodes", type=int, default=d.dagger_episodes, help="episodes per DAgger round")
    g = p.add_argument_group("MAPPO (--algo mappo)")
    g.add_argument("--envs", type=int, default=d.envs, help="episodes stepped in lockstep per rollout (default 8)")
    g.add_argument("--epochs", type=int, default=d.epochs, help="passes over each rollout (default 4)")
    g.add_argument("--minibatches", type=int, default=d.minibatches, help="minibatches per pass (default 4)")
    g.add_argument("--clip", type=float, default=d.clip, help="PPO ratio and value clip (default 0.2)")
    g.add_argument("--gae-lambda", type=float, default=d.gae_lambda, help="GAE lambda (default 0.95)")
    g.add_argument("--ent-coef", type=float, default=d.ent_coef, help="entropy bonus weight (default 0.01)")
    g.add_argument(
        "--reward",
        choices=REWARDS,
        default=d.reward,
        help="training reward: eq9 (the paper's, default), difference (each UAV's marginal contribution to the "
        "best connected component's coverage) or rendezvous (difference plus a pull toward the target's centroid "
        "for UAVs whose group is not the whole swarm) or meet (the same pull toward the meeting point, the target's "
        "point nearest its centroid) or meet-share (meet with the difference reward divided by the live swarm's limit, "
        "so that small swarms on large targets are paid as much as full ones) or meet-gap (meet plus, in swarms that "
        "could cover the whole target, a pull on each UAV that covers nothing alone toward the nearest uncovered "
        "point) or meet-cell (meet-gap plus, in the same swarms, a pull on every other UAV toward the nearest "
        "uncovered point of its own Voronoi cell) or meet-fill (meet-cell with the difference reward counted, in "
        "swarms that could cover the target more than once, on disks shrunk to just cover it once) or meet-centroid "
        "(meet-cell plus, in swarms that could cover the whole target, a pull on every UAV toward the centroid of its "
        "own Voronoi cell of the target); eval always reports Eq. 9",
    )
    g.add_argument(
        "--pull",
        type=float,
        default=d.pull,
        help="the pull of rendezvous and meet: reward per unit of distance to the target's centroid (meet: to the "
        "meeting point) for a UAV with no group (default 10)",
    )
    g.add_argument(
        "--dist",
        choices=("gaussian", "categorical"),
        default=d.dist,
        help="exploration: gaussian (a thrust drawn around the softmax thrust the flown actor applies; default) "
        "or categorical (one of the five actions drawn from the softmax)",
    )
    g.add_argument(
        "--actions",
        choices=tuple(ACTION_MODES),
        default=d.actions,
        help="the actor's actions: soft5 (five weights read as a thrust; default), soft5+rally (a sixth weight on "
        "the step toward the target's centroid, which the learner may choose when a group is short of the fleet) "
        "or soft5+meet (the same toward the meeting point on the target), or soft5+meet-short (soft5+meet with the "
        "sixth weight withheld once the group is the whole fleet); --algo mappo, --dist gaussian",
    )
    g.add_argument(
        "--std-max",
        type=float,
        default=d.std_max,
        help="cap on the Gaussian exploration spread (default 1.65, no cap in practice; a lower cap sharpens the "
        "flown mean thrust, e.g. to fine-tune a run with --resume)",
    )
    g.add_argument(
        "--warm-start",
        default=d.warm_start,
        metavar="RUN/train_state.pt",
        help="start from another MAPPO run's networks, at its end or at a snapshot (RUN/train_state_epN.pt; "
        "new observation inputs get zero weights; with wider --hidden layers than its own, the added units "
        "start with zero outgoing weights, so the nets compute what they did; a fresh optimizer and episode "
        "count; recorded in the checkpoints' meta), or from an actor file (ACTOR.pt, this run's layout, "
        "actions and --hidden): its actor, with a fresh value and spread (see --value-warmup)",
    )
    g.add_argument(
        "--value-warmup",
        type=int,
        default=d.value_warmup,
        metavar="EPISODES",
        help="the run's first EPISODES episodes update only the value (the actor and its spread are held), so a "
        "fresh value learns the warm-started actor's returns before its advantages move the actor (default 0)",
    )
    p.add_argument(
        "--collision-discount",
        type=float,
        default=d.collision_discount,
        metavar="GAMMA",
        help="Eq. 8's collision discount gamma_r in every training env, in (0, 1] (the paper's 0.99 is every "
        "shipped scenario's); evaluation and the learning curve keep each scenario's own (default 0: its own)",
    )
    p.add_argument(
        "--collision-cost",
        type=float,
        default=d.collision_cost,
        metavar="COST",
        help="subtracted from a UAV's training reward for each collision pair it is in after a step, whatever it "
        "covers (Eq. 9's scale: 100 is the whole target), in [0, 100]; evaluation keeps Eq. 9 (default 0: none)",
    )
    p.add_argument(
        "--teacher-coef",
        type=float,
        default=d.teacher_coef,
        metavar="C",
        help="MAPPO: add C x the squared gap between the actor's mean thrust and --teacher's thrust to the loss, "
        "on the states the actor visits in swarms whose limit is at least --teacher-limit (DAgger's labels; the actor is then a student, "
        "its meta names the teacher), in [0, 100] (default 0: no teacher)",
    )
    p.add_argument(
        "--teacher-limit",
        type=float,
        default=d.teacher_limit,
        metavar="L",
        help="MAPPO with --teacher-coef: the teacher labels the swarms whose limit, min(1, N pi r^2 / area), is at "
        "least L, in (0, 1] (default 1: the swarms that could cover the whole target)",
    )
    p.add_argument(
        "--anchor",
        default=d.anchor,
        metavar="ACTOR.pt",
        help="MAPPO: a frozen actor whose mean thrust the actor is held to on the rows --teacher does not "
        "label (every live row without a teacher), weighted by --anchor-coef",
    )
    p.add_argument(
        "--anchor-coef",
        type=float,
        default=d.anchor_coef,
        metavar="C",
        help="weight of the squared gap to --anchor's mean thrust, in [0, 100] (default 0: no anchor)",
    )
    p.add_argument(
        "--symmetric",
        action="store_true",
        default=d.symmetric,
        help="MAPPO: train the actor as learned-sym flies it: the policy's mean thrust (sampled around, and pulled by "
        "--teacher and --anchor) is the mean over the square's eight turns and mirrors of the actor's thrust for each "
        "turned view, turned back",
    )
    p.add_argument(
        "--keep-links",
        action="store_true",
        default=d.keep_links,
        help="fly each sampled thrust through learned-links' rule before the env steps (the learner records what it "
        "asked for; the rule is part of the env it learns in)",
    )
    p.add_argument(
        "--compact-links",
        action="store_true",
        default=d.compact_links,
        help="with --keep-links: hold each link within 3r as well, as learned-compact flies",
    )
    g.add_argument("--vf-coef", type=float, default=d.vf_coef, help="value loss weight (default 0.5)")
    p.add_argument(
        "--random-mix",
        choices=RANDOM_MIXES,
        default=d.random_mix,
        help="random targets: paper (4..--max-agents UAVs, r 0.12), wide (2-32 UAVs, r 0.05-0.15, comm 2r-1.0) or "
        "rooms (wide, a third of it corridors and rooms joined by passages a few disks wide) or sparse (rooms, "
        "with small swarms on large targets and short comm ranges as common as the rest) or fragments (sparse, half "
        "of it thin targets, comm ranges 2r-6r: swarms that start in pieces) or sparse+small (sparse, a quarter "
        "of it 2-5 UAVs on targets they could cover 60-120%% of) or sparse+small-half (the same, half of it) or "
        "sparse+small+narrow (sparse+small, its corridors and passages down to one radius wide, passages longer) or "
        "sparse+small+few (sparse+small, a fifth of the rest 2-5 UAVs on targets they could cover 4-60%% of) or "
        "sparse+small+few+dense (sparse+small+few, a quarter of the rest 8-32 UAVs whose disks could cover the "
        "target 1.6-5 times over) or sparse+small+few+dense-half (the same, half of the rest) or "
        "sparse+small+few+dense+close (the same, a fifth of it with comm ranges of "
        "1.2r-2r) or sparse+small+few+dense+frames (the same mix, a quarter of it instead bands 2.2-5 radii wide "
        "around a polygon, closed or cut open) or dense (those 8-32 UAVs alone)",
    )
    p.add_argument(
        "--snapshots",
        type=_episodes,
        default=None,
        metavar="E,E,...",
        help="episodes after which actor_epE.pt is kept (default 1000,2000,5000; 0 is the untrained actor)",
    )
    p.add_argument(
        "--eval-every",
        type=int,
        default=d.eval_every,
        help="evaluate the deterministic actor on the training scenarios every K episodes (MAPPO; 0: never)",
    )
    p.add_argument("--eval-episodes", type=int, default=d.eval_episodes, help="seeded episodes per evaluation")
    p.add_argument(
        "--bench",
        action="store_true",
        help="instead of training, print each learner's updates/s, its rollout's env-steps/s, and the batched rollout "
        "beside VMAS's at batches 1, 64 and 1,024 (a short run)",
    )
    p.add_argument("--no-progress", action="store_true")


def _episodes(text: str) -> tuple[int, ...]:
    try:
        values = tuple(sorted({int(v) for v in text.split(",") if v.strip()}))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected episode numbers separated by commas, got {text!r}") from None
    if any(v < 0 for v in values):
        raise argparse.ArgumentTypeError(f"episode numbers must be >= 0, got {text!r}")
    return values


def run(args: argparse.Namespace) -> int:
    from agents.config import TrainConfig
    from sandbox.core.errors import UserError

    opts = {name: getattr(args, name) for name in TrainConfig.option_names()}
    opts |= {"scenarios": list(args.scenarios), "hidden": tuple(args.hidden), "snapshots": args.snapshots}
    cfg = TrainConfig.for_algo(opts.pop("algo"), **opts)
    if args.bench:
        from agents.bench import bench_learners, bench_vmas

        bench_learners(cfg)
        bench_vmas()
        return 0
    if args.out is None:
        raise UserError("--out: required (the folder the run is written to)")
    if cfg.algo == "mappo":
        from agents.train_mappo import train_mappo as trainer
    else:
        from agents.train import train as trainer
    summary = trainer(cfg, args.out, resume=args.resume, overwrite=args.overwrite, progress=not args.no_progress)
    return 128 + summary["signal"] if summary["signal"] else 0
