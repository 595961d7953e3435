"""The command-line entry: each command configures only itself, so a quick command stays quick."""

import subprocess
import sys

from sandbox.cli import COMMANDS, build_parser
from tests.helpers import ROOT


def test_check_imports_neither_torch_nor_pygame():
    code = (
        "import sys, main\n"
        "rc = main.main(['check', 'default'])\n"
        "print(rc, sorted(m for m in ('torch', 'pygame', 'agents') if m in sys.modules))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.splitlines()[-1] == "0 []"


def test_every_command_configures_and_parses_its_defaults():
    parser = build_parser()
    required = {"train": ["--out", "x"], "check": ["default"]}
    for name, (module, _) in COMMANDS.items():
        args = parser.parse_args([name, *required.get(name, [])])
        assert args.command == name and args._module == module
