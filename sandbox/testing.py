"""Assertions for failure-injection tests, pytest-friendly: one message naming the metric,
the threshold and the value seen.

    from sandbox.testing import assert_connected, assert_recovers

    sb.kill(["uav_2", "uav_5"])
    assert_recovers(sb, to=0.9, within=50)   # back to 90% of the level before the kill
    assert_connected(sb, within=30)          # one component again within 30 steps
"""

from __future__ import annotations

from typing import Any

from .core.recovery import coverage_limit


def assert_recovers(session: Any, to: float = 0.9, within: int = 50, before: float | None = None) -> int:
    """Run ``session`` until connected coverage is back to ``to`` x the level before the last fault
    (or the survivors' limit, if lower), at most ``within`` steps; the steps it took.

    ``before`` defaults to the connected coverage just before the last failure
    the session knows of (or the current coverage if there was none).
    """
    if before is None:
        before = _before_last_fault(session)
    m = session.metrics()
    limit = coverage_limit(m["alive"], session.scenario.coverage_radius, session.env.target_area)
    goal = to * min(before, limit)
    took = session.run_until(lambda mm: mm["connected_coverage"] >= goal - 1e-12, within)
    if took is None:
        seen = session.metrics()["connected_coverage"]
        raise AssertionError(
            f"connected_coverage did not recover to {100 * goal:.1f}% ({to:g} x min(before {100 * before:.1f}%, "
            f"limit {100 * limit:.1f}%)) within {within} steps: {100 * seen:.1f}% at step {session.t}"
        )
    return took


def assert_connected(session: Any, within: int = 50) -> int:
    """Run ``session`` until the live swarm is one component, at most ``within`` steps; the steps it took."""
    took = session.run_until(lambda m: m["components"] == 1, within)
    if took is None:
        raise AssertionError(
            f"components did not reach 1 within {within} steps: {session.metrics()['components']} at step {session.t}"
        )
    return took


def _before_last_fault(session: Any) -> float:
    kills = session.kills
    if not kills:
        return float(session.metrics()["connected_coverage"])
    step = kills[-1][0]
    return float(session.env.history[step]["connected_coverage"])
