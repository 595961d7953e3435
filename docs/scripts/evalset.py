"""Fly a policy over a set of scenario files and tabulate the held-out bars of docs/training.md.

python docs/scripts/evalset.py fly [--seed S] [--episodes E] DIR TAG POLICY [ACTOR] FILES...  # DIR/TAG/<stem>.json
python docs/scripts/evalset.py table DIR[+WIDE] TAG=LABEL ...       # the markdown table of those flights
python docs/scripts/evalset.py rule DIR TAG ...                     # the rule's 50 bars over the 37 scenarios

``fly`` runs ``main.py eval FILE --episodes 20 --seed 0 --json --policy POLICY [--actor ACTOR]`` for each
file without a result in ``DIR/TAG`` (files already flown are skipped) and writes its JSON atomically
(``--seed 20``: episodes 20-39, the fresh seeds that re-fly a deciding cell; ``--episodes 100``: a wider
flight of the noisy cells). ``table`` prints one row per
scenario (its limit, then each flight's share of the limit) and a last row with the bars met and the mean
share. A learned flight meets a bar where it reaches 90% of the limit and at least ``lloyd``, ties within
``TIE`` included (bold where it misses); for ``lloyd`` and ``lloyd-fine`` the count is of the cells at 90%.
The table needs a flight tagged ``lloyd``. With ``DIR+WIDE`` a cell that ``WIDE/TAG`` holds is read from there
(a wider flight of that cell) and the rest from ``DIR/TAG``.

``rule`` reads flights of the shipped scenarios (``fly DIR TAG POLICY [ACTOR] scenarios/paper-*.toml
scenarios/freeform-*.toml scenarios/gen-*.toml scenarios/holdout*.toml``, ``lloyd`` among them) and prints,
per group, the mean share, the cells at 90% and the cells at least ``lloyd``; the rule's 50 bars are both
bars on the paper's 9, the generalisation set's 10 and held-out set 1's 6 (and the mean is of those 25).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from sandbox.files import atomic_write_bytes

EPISODES, SEED, BAR = 20, 0, 0.9
#: shares this close count as equal: two swarms whose disks all lie inside the target cover the same area,
#: summed in another order (1e-16 apart), and a learned flight level with ``lloyd`` there meets its bar
TIE = 1e-12
BASELINES = ("lloyd", "lloyd-fine")


def meets(share: float, lloyd: float | None = None) -> bool:
    """Whether ``share`` of the limit meets its bars: 90% of the limit, and at least ``lloyd``'s share unless
    ``lloyd`` is None (a baseline's count is of the cells at 90%); ties within :data:`TIE` meet them."""
    return share >= BAR - TIE and (lloyd is None or share >= lloyd - TIE)


def fly(
    out: Path, tag: str, policy: str, actor: str | None, files: list[str], seed: int = SEED, episodes: int = EPISODES
) -> int:
    """Evaluate ``policy`` on every file not yet flown under ``out / tag``; returns the exit status."""
    (out / tag).mkdir(parents=True, exist_ok=True)
    for f in files:
        dest = out / tag / f"{Path(f).stem}.json"
        if dest.exists():
            continue
        cmd = [sys.executable, "main.py", "eval", f, "--episodes", str(episodes), "--seed", str(seed), "--json"]
        cmd += ["--policy", policy] + (["--actor", actor] if actor else [])
        res = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if res.returncode != 0:
            print(f"{f}: eval failed: {res.stderr.strip().splitlines()[-1:]}", file=sys.stderr)
            return 2
        atomic_write_bytes(dest, res.stdout.encode())
        print(f"{tag} {Path(f).stem}: {100 * json.loads(res.stdout)['coverage_of_limit']:.1f}% of the limit")
    return 0


def flight(out: Path, tag: str) -> dict[str, dict]:
    """The ``eval --json`` results flown under ``out / tag``, by scenario file stem; ``out`` named
    ``DIR+WIDE`` reads ``DIR / tag`` with the cells ``WIDE / tag`` holds taken from there."""
    found: dict[str, dict] = {}
    for part in str(out).split("+"):
        found |= {p.stem: json.loads(p.read_text()) for p in (Path(part) / tag).glob("*.json")}
    return found


def table(out: Path, flights: list[tuple[str, str]]) -> str:
    """The markdown table of ``flights`` ((tag, label) pairs) over the scenarios ``lloyd`` flew."""
    runs = {tag: flight(out, tag) for tag, _ in flights}
    lloyd = runs["lloyd"]
    names = sorted(lloyd)
    head = ["scenario", "limit", *(label for _, label in flights)]
    lines = ["| " + " | ".join(head) + " |", "| --- | " + " | ".join("---:" for _ in head[1:]) + " |"]
    bars = {tag: 0 for tag, _ in flights}
    shares: dict[str, list[float]] = {tag: [] for tag, _ in flights}
    for name in names:
        cells = [f"`{name}`", f"{100 * lloyd[name]['limit']:.0f}%"]
        for tag, _ in flights:
            res = runs[tag].get(name)
            if res is None:
                cells.append("")
                continue
            share = res["coverage_of_limit"]
            shares[tag].append(share)
            met = meets(share, None if tag in BASELINES else lloyd[name]["coverage_of_limit"])
            bars[tag] += met
            text = f"{100 * share:.1f}"
            cells.append(text if met or tag in BASELINES else f"**{text}**")
        lines.append("| " + " | ".join(cells) + " |")
    last = ["bars met (mean)", ""]
    last += [f"{bars[t]} ({100 * sum(shares[t]) / max(1, len(shares[t])):.1f}%)" for t, _ in flights]
    lines.append("| " + " | ".join(last) + " |")
    return "\n".join(lines)


#: the rule's groups of shipped scenarios (file-name prefixes) and whether their bars count in the 50
GROUPS = (
    ("paper", ("paper-",), True),
    ("generalisation", ("freeform-", "gen-"), True),
    ("held out 1", ("holdout-",), True),
    ("held out 2", ("holdout2-",), False),
    ("held out 3", ("holdout3-",), False),
)


def rule(out: Path, tags: list[str]) -> str:
    """One line per flight: each group's mean share, cells at 90% and cells at least ``lloyd``; the 50 bars."""
    lloyd = {name: r["coverage_of_limit"] for name, r in flight(out, "lloyd").items()}
    lines = []
    for tag in tags:
        got = {name: r["coverage_of_limit"] for name, r in flight(out, tag).items()}
        parts, bars, shares = [], 0, []
        for label, prefixes, counted in GROUPS:
            names = sorted(n for n in lloyd if n.startswith(prefixes))
            flown = [n for n in names if n in got]
            cells = [got[n] for n in flown]
            at90 = sum(meets(got[n]) for n in flown)
            over = sum(got[n] >= lloyd[n] - TIE for n in flown)
            bars += (at90 + over) if counted else 0
            shares += cells if counted else []
            mean = 100 * sum(cells) / max(1, len(cells))
            parts.append(f"{label} {mean:.1f}% ({at90}/{len(names)} at 90%; {over}/{len(names)} >= lloyd)")
        mean25 = 100 * sum(shares) / max(1, len(shares))
        lines.append(f"{tag}: {bars} of 50 bars; " + "; ".join(parts) + f"; mean of {len(shares)} {mean25:.2f}%")
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    opts = {"--seed": SEED, "--episodes": EPISODES}
    while len(argv) >= 3 and argv[0] == "fly" and argv[1] in opts:
        if not argv[2].isdigit() or (argv[1] == "--episodes" and int(argv[2]) == 0):
            least = "1" if argv[1] == "--episodes" else "0"
            print(f"{argv[1]}: {argv[2]!r} is not a whole number of {least} or more", file=sys.stderr)
            return 2
        opts[argv[1]], argv = int(argv[2]), ["fly", *argv[3:]]
    if len(argv) >= 5 and argv[0] == "fly":
        out, tag, policy, rest = Path(argv[1]), argv[2], argv[3], argv[4:]
        actor = rest.pop(0) if rest and rest[0].endswith(".pt") else None
        return fly(out, tag, policy, actor, rest, opts["--seed"], opts["--episodes"])
    if len(argv) >= 3 and argv[0] == "table":
        print(table(Path(argv[1]), [tuple(a.split("=", 1)) if "=" in a else (a, a) for a in argv[2:]]))
        return 0
    if len(argv) >= 3 and argv[0] == "rule":
        print(rule(Path(argv[1]), argv[2:]))
        return 0
    print("\n".join(line for line in __doc__.splitlines() if line.startswith("python ")), file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
