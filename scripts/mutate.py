"""One group of ``make mutate``: mutmut 3 over some modules against their own tests.

``python scripts/mutate.py GROUP [MUTANT_PATTERN ...]`` reads ``[tool.mutmut]`` and the
group's ``[tool.shvis.mutate.GROUP]`` table from ``pyproject.toml`` (``mutate``: the files,
``tests``: the test paths), and runs ``mutmut run --max-children 1`` with the files to
mutate, the test paths (plus every option of ``[tool.mutmut]``'s test selection: the same
tests left out) and the folder ``mutants/GROUP`` replaced. mutmut keeps its results there,
so a second run tests only what changed; patterns (``'shvis.sh.basis.*'``) re-run those.
``python scripts/mutate.py GROUP show MUTANT`` prints one mutant's change and verdict.
"""

from __future__ import annotations

import dataclasses
import sys
import tomllib
from pathlib import Path


def group_tables(pyproject: Path = Path("pyproject.toml")) -> dict[str, dict[str, list[str]]]:
    """The ``[tool.shvis.mutate.*]`` tables: group name to ``mutate`` and ``tests`` lists."""
    return tomllib.loads(pyproject.read_text())["tool"]["shvis"]["mutate"]


def selection_options(selection: list[str]) -> list[str]:
    """The options of a pytest selection, its paths dropped (``-m``'s value is kept)."""
    kept = []
    for i, token in enumerate(selection):
        if token.startswith("-") or (i > 0 and selection[i - 1] == "-m"):
            kept.append(token)
    return kept


def main(argv: list[str]) -> int:
    """Run one group; returns mutmut's exit status."""
    groups = group_tables()
    if not argv or argv[0] not in groups:
        print(f"usage: mutate.py GROUP [PATTERN ...]; groups: {', '.join(groups)}", file=sys.stderr)
        return 2
    name, patterns = argv[0], argv[1:]
    group = groups[name]
    # mutmut reads its configuration once, on import of its command line: set it first.
    from mutmut import configuration

    base = configuration._load_config()
    mutants_dir = Path("mutants") / name
    configuration._config = dataclasses.replace(
        base,
        only_mutate=list(group["mutate"]),
        pytest_add_cli_args_test_selection=list(group["tests"])
        + selection_options(base.pytest_add_cli_args_test_selection),
        mutants_dir=mutants_dir,
        resolved_mutated_source_paths=[
            (Path.cwd() / mutants_dir / p).resolve() for p in base.source_paths
        ],
        log_file_path=str(mutants_dir / "mutmut-debug.log"),
    )
    from mutmut.__main__ import cli

    if patterns[:1] == ["show"]:
        command = patterns
    else:
        command = ["run", "--max-children", "1", *patterns]
    return cli.main(command, standalone_mode=False) or 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
