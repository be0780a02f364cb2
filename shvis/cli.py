"""The ``shvis`` command: one entry point, one sub-command per job.

Every sub-command prints where it wrote its outputs; bad input ends with a one-line
message naming the file and the problem, and exit status 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

DEFAULT_OUT = Path("out")
BENCH_SUITES = ("sh",)


class UserError(Exception):
    """A problem with the user's input: printed as one line, exit status 2."""


def _demo(args: argparse.Namespace) -> None:
    from shvis.render.lobes import save_basis_picture

    path = save_basis_picture(args.output, lmax=args.lmax)
    print(f"wrote the SH basis lobes (l = 0..{args.lmax}) to {path.resolve()}")


def _bench(args: argparse.Namespace) -> None:
    suites = BENCH_SUITES if args.suite == "all" else (args.suite,)
    for suite in suites:
        if suite == "sh":
            from shvis.bench.sh import run as run_suite
        written = run_suite(args.out_dir, quick=args.quick)
        for path in written:
            print(f"wrote {path}")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``shvis`` with all sub-commands."""
    parser = argparse.ArgumentParser(prog="shvis", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="run the main job on the built-in demo scene")
    demo.add_argument(
        "-o",
        "--output",
        type=Path,
        default=DEFAULT_OUT / "demo" / "lobes.png",
        help="PNG to write (default: %(default)s)",
    )
    demo.add_argument("--lmax", type=int, default=4, help="highest band shown (default: 4)")
    demo.set_defaults(func=_demo)

    bench = sub.add_parser("bench", help="speed/accuracy benchmarks writing JSON + PNG charts")
    bench.add_argument("suite", choices=(*BENCH_SUITES, "all"))
    bench.add_argument(
        "--out-dir",
        type=Path,
        default=Path("bench") / "results",
        help="where JSON and charts go (default: %(default)s)",
    )
    bench.add_argument(
        "--quick",
        action="store_true",
        help="fewer sizes and repeats: a smoke run, not for the README numbers",
    )
    bench.set_defaults(func=_bench)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``shvis``; returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except (UserError, ValueError, FileNotFoundError, OSError) as exc:
        print(f"shvis {args.command}: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
