"""pyproject.toml and the pinned requirements files say the same thing."""

import re
import tomllib

from tests.helpers import ROOT


def _pins(path):
    pins = {}
    for line in (ROOT / path).read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            m = re.fullmatch(r"([A-Za-z0-9_.-]+)==([^\s;]+)", line)
            assert m, f"{path}: {line!r} is not pinned with =="
            pins[m.group(1).lower().replace("_", "-")] = m.group(2)
    return pins


def _spec(dep):
    name, _, version = dep.partition("==")
    return name.strip().lower().replace("_", "-"), version.strip()


def test_every_dependency_is_pinned_the_same_in_the_lock():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    lock = _pins("requirements.txt")
    dev = _pins("requirements-dev.txt")
    for dep in meta["dependencies"]:
        name, version = _spec(dep)
        assert version, f"pyproject.toml: {dep!r} is not pinned"
        assert lock.get(name) == version, f"{name}: pyproject {version}, requirements.txt {lock.get(name)}"
    for dep in meta["optional-dependencies"]["dev"]:
        name, version = _spec(dep)
        assert dev.get(name) == version, f"{name}: pyproject {version}, requirements-dev.txt {dev.get(name)}"


def test_torch_stays_on_the_cpu_wheel_pin():
    assert _pins("requirements.txt")["torch"] == "2.13.0"


def test_pygame_ce_and_never_pygame():
    for path in ("requirements.txt", "requirements-dev.txt"):
        assert "pygame" not in _pins(path), path
    assert "pygame-ce" in _pins("requirements.txt")
