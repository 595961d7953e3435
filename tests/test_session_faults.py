"""Faults through the session API: inject now, replay on seek, recovery figures."""

import pytest

from sandbox.core.errors import UserError
from tests.helpers import session


def test_inject_an_event_and_a_process_and_seek_back():
    sb = session("paper-exp1-n8", policy="lloyd", seed=2)
    sb.run(40)
    sb.inject("kill_where:rule=highest_degree,count=1")
    assert sb.metrics()["alive"] == 7
    sb.run(5)
    sb.inject("link_dropout:p=1")
    sb.run(3)
    assert sb.metrics()["components"] == sb.metrics()["alive"] == 7  # every link down
    final = (sb.positions().copy(), sb.metrics())
    sb.seek(10)
    sb.seek(48)
    pos, m = sb.positions(), sb.metrics()
    assert m == final[1] and ((pos == final[0]) | (pos != pos)).all()  # equal, NaN where dead


def test_recovery_after_a_kill_made_here():
    sb = session("paper-exp1-n8", policy="lloyd", seed=0)
    sb.run(75)
    assert sb.recovery() is None
    sb.kill(["uav_2", "uav_5"])
    sb.run(30)
    r = sb.recovery()
    assert r["fault_step"] == 75 and r["dip"] < r["coverage_before"]
    assert r["time_to_recover"] is not None and r["time_to_recover"] >= 1


def test_a_bad_spec_is_refused_before_it_enters_the_run():
    sb = session("default", policy="idle")
    with pytest.raises(UserError, match=r"spec.p: must be a number in \[0, 1\], got 3"):
        sb.inject("link_dropout:p=3")
    assert sb.log == []
