"""What several test modules share: paths, the shipped scenarios, a session with a named policy."""

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = sorted((ROOT / "scenarios").glob("*.toml"))


def session(scenario="default", policy="lloyd", seed=0, actor=None, **kwargs):
    """A :class:`Session` flying ``agents.policies.make_policy(policy)`` (what the CLI wires in)."""
    from agents.policies import make_policy
    from sandbox.session import Session

    return Session.from_scenario(
        scenario, policy=lambda env: make_policy(policy, env, actor, seed=seed), seed=seed, **kwargs
    )
