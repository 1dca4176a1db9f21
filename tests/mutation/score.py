"""The mutation score per module, from mutmut's results and the equivalent mutants of
tests/mutation/README.md.

Run from the repository root after ``mutmut run`` (``make mutation`` does both):

    python tests/mutation/score.py

A mutant counts as killed when a test failed, timed out or crashed on it; ``survived`` and ``no
tests`` (no fast test covers the mutated function) count against the score; a mutant listed in the
README's table of equivalent mutants (a line ``| `name` | reason |``) is left out of the
denominator (unless a test kills it: then it counts as killed and is named as a stale entry, since
mutmut renumbers a function's mutants when the function changes), and so is one mutmut has not
checked yet (an interrupted run): the score is killed / (checked - equivalent), and the
``checked`` column says how much of a module ran.
Prints one row per module and the survivors not yet dealt with; exit status 1 if any is left.
"""

from __future__ import annotations

import re
import subprocess
import sys
from collections import Counter, defaultdict
from pathlib import Path

README = Path(__file__).with_name("README.md")
# a mutant that crashes the test process (a segfault: e.g. an array doubled at every step)
# fails its tests as surely as an assertion
KILLED = {"killed", "timeout", "segfault"}


def equivalent_mutants(text: str) -> dict[str, str]:
    """``name -> reason`` of every row ``| `name` | reason |`` of the README."""
    return {m[1]: m[2].strip() for m in
            re.finditer(r"^\| `([\w.ǁ]+__mutmut_\d+)` \| (.*?) \|\s*$", text, flags=re.M)}


def module_of(mutant: str) -> str:
    """``repro.learning.module.xǁBehaviorModuleǁrecord__mutmut_3``: ``repro/learning/module.py``."""
    dotted = re.split(r"\.x[_ǁ]", mutant, maxsplit=1)[0]
    return dotted.replace(".", "/") + ".py"


def results(argv: list[str]) -> dict[str, str]:
    out = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"],
                         capture_output=True, text=True, check=True).stdout
    return {m[1]: m[2] for m in re.finditer(r"^\s*(\S+__mutmut_\d+): (.+?)\s*$", out, re.M)}


def main(argv: list[str]) -> int:
    status = results(argv)
    equivalent = equivalent_mutants(README.read_text())
    table: dict[str, Counter] = defaultdict(Counter)
    left = []
    stale_kill = []
    for name, st in sorted(status.items()):
        row = table[module_of(name)]
        row["mutants"] += 1
        if st == "not checked":
            continue
        row["checked"] += 1
        if name in equivalent and st in KILLED:
            # mutmut numbers a function's mutants in order, so an edit of the function
            # renumbers them: a listed name that a test kills is no longer the one listed
            stale_kill.append(name)
        if name in equivalent and st not in KILLED:
            row["equivalent"] += 1
        elif st in KILLED:
            row["killed"] += 1
        else:
            row[st.replace(" ", "_")] += 1
            left.append(f"{name}: {st}")
    print("| module | mutants | checked | killed | equivalent | survived | no tests | other "
          "| score |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    total = Counter()
    for module in sorted(table):
        row = table[module]
        total.update(row)
        print(line(module, row))
    print(line("**all**", total))
    stale = sorted(n for n in equivalent if status.get(n, "not checked") == "not checked")
    if stale:
        print("\nlisted as equivalent but not checked in this run:\n  " + "\n  ".join(stale))
    if stale_kill:
        print("\nlisted as equivalent but killed (renumbered? fix the README):\n  "
              + "\n  ".join(stale_kill))
    if left:
        print(f"\n{len(left)} not killed and not listed as equivalent:\n  " + "\n  ".join(left))
    return 1 if left or stale_kill else 0


def line(module: str, row: Counter) -> str:
    counted = row["checked"] - row["equivalent"]
    other = counted - row["killed"] - row["survived"] - row["no_tests"]
    score = f"{100 * row['killed'] / counted:.1f}%" if counted else "-"
    return (f"| {module} | {row['mutants']} | {row['checked']} | {row['killed']} | "
            f"{row['equivalent']} | "
            f"{row['survived']} | {row['no_tests']} | {other} | {score} |")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
