"""Scenario files: random bytes, text and documents never crash the loader (one line or a scenario)."""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sandbox import ScenarioError, load_scenario, parse_scenario
from tests.core.scenario_docs import BASE, to_toml

FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)

scalars = st.one_of(
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, 1, -1, 0.0, 0.5, 1e-300, 1e300, "random", "fixed", "uav_0", "uav_99", ""]),
    st.text(max_size=8),
    st.booleans(),
)
values = st.recursive(
    scalars,
    lambda inner: st.one_of(
        st.lists(inner, max_size=5),
        st.dictionaries(st.sampled_from(["step", "kill", "count", "x", "polygon"]), inner, max_size=3),
    ),
    max_leaves=12,
)
#: Every key path of the base document (table, key).
PATHS = [(None, k) for k in BASE] + [(t, k) for t, tab in BASE.items() if isinstance(tab, dict) for k in tab]


@st.composite
def mutated_documents(draw: st.DrawFn) -> dict[str, Any]:
    """The base document with a few keys replaced, removed or added."""
    doc = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 4))):
        table, key = draw(st.sampled_from(PATHS))
        holder = doc if table is None else doc.get(table)
        if not isinstance(holder, dict):
            continue
        action = draw(st.sampled_from(["replace", "replace", "drop", "add"]))
        if action == "replace":
            holder[key] = draw(values)
        elif action == "drop":
            holder.pop(key, None)
        else:
            holder[draw(st.text(min_size=1, max_size=6))] = draw(values)
    return doc


def _only_scenario_errors(call: Callable[[], Any]) -> None:
    try:
        call()
    except ScenarioError as exc:
        assert "\n" not in str(exc)


@FUZZ
@given(st.binary(max_size=300))
def test_random_bytes_never_crash(tmp_path_factory, data):
    p = tmp_path_factory.getbasetemp() / "fuzz.toml"
    p.write_bytes(data)
    _only_scenario_errors(lambda: load_scenario(p))


@FUZZ
@given(st.text(max_size=200))
def test_random_text_never_crashes(text):
    _only_scenario_errors(lambda: parse_scenario(text, "fuzz.toml"))


@FUZZ
@given(mutated_documents())
def test_random_toml_documents_never_crash(doc):
    text = to_toml(doc)
    _only_scenario_errors(lambda: parse_scenario(text, "fuzz.toml"))


@FUZZ
@given(st.dictionaries(st.sampled_from(list(BASE) + ["junk"]), values, max_size=8))
def test_random_dicts_never_crash(doc):
    _only_scenario_errors(lambda: parse_scenario(to_toml(doc), "fuzz.toml"))
