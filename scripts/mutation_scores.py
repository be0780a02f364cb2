"""Mutation scores per module from mutmut's results in ``mutants/`` (``make mutate``).

Reads the ``*.py.meta`` files mutmut 3 leaves beside each mutated copy and prints, per
module, the mutants killed (a test failed, timed out or crashed), survived, without a
covering fast test, and not yet run; the score is killed over all that were run (a mutant
with no covering test counts as not killed). ``--survivors`` lists the mutant names too
(``mutmut show NAME`` prints the change).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path

#: mutmut 3's exit codes of a finished mutant, by what they mean here.
KILLED = {1, 3, 24, -24, 152, 255, 36, -11, -9}
SURVIVED = {0}
NO_TESTS = {5, 33}


def verdict(exit_code: int | None) -> str:
    """``killed``, ``survived``, ``no tests`` or ``not run`` for one mutant's exit code."""
    if exit_code is None:
        return "not run"
    if exit_code in KILLED:
        return "killed"
    if exit_code in SURVIVED:
        return "survived"
    if exit_code in NO_TESTS:
        return "no tests"
    return "killed"  # mutmut's "suspicious": the tests did not pass


def main(argv: list[str] | None = None) -> int:
    """Print the table (Markdown) of ``mutants/``; returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mutants", type=Path, default=Path("mutants"))
    parser.add_argument("--survivors", action="store_true", help="list the surviving mutants")
    args = parser.parse_args(argv)
    metas = sorted(args.mutants.glob("**/shvis/**/*.py.meta"))
    if not metas:
        print(f"{args.mutants}: no mutmut results (run `make mutate` first)", file=sys.stderr)
        return 1
    print("| module | killed / run | score | survived | no tests | not run |")
    print("|---|---|---|---|---|---|")
    survivors = []
    for meta in metas:
        results = json.loads(meta.read_text())["exit_code_by_key"]
        if not results:
            continue
        counts = Counter(verdict(code) for code in results.values())
        run = counts["killed"] + counts["survived"] + counts["no tests"]
        score = f"{100 * counts['killed'] / run:.1f} %" if run else "-"
        path = meta.relative_to(args.mutants).as_posix().removesuffix(".py.meta")
        module = path[path.index("shvis/") :]  # after the group's folder
        print(
            f"| {module.replace('/', '.')} | {counts['killed']} / {run} | {score} "
            f"| {counts['survived']} | {counts['no tests']} | {counts['not run']} |"
        )
        survivors += [name for name, code in results.items() if verdict(code) == "survived"]
    if args.survivors:
        print()
        print("\n".join(survivors))
    return 0


if __name__ == "__main__":
    sys.exit(main())
