"""The committed benchmark report: generated from the committed JSON, quoted by the README."""

import re
from pathlib import Path

from shvis.bench.report import build_report, sig

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "benchmarks"
REPORT = ROOT / "docs" / "benchmarks.md"
NUMBER = re.compile(r"\d+(?:,\d{3})*(?:\.\d+)?(?:e[+-]\d+)?")


def test_the_report_regenerates_byte_for_byte_from_the_committed_json():
    assert build_report(RESULTS, REPORT) == REPORT.read_text(encoding="utf-8"), (
        "docs/benchmarks.md is not what `shvis bench report --out-dir docs/benchmarks` "
        "makes of the committed JSON: regenerate it, do not edit it"
    )


def benchmark_text(readme: str) -> str:
    """The README's benchmark sections (from their heading to the next ``## ``), code out."""
    parts = re.findall(r"^## Benchmarks.*?(?=^## (?!Benchmarks))", readme + "\n## end", re.S | re.M)
    assert parts, "the README has no benchmark section"
    text = "\n".join(parts)
    return re.sub(r"`[^`]*`", "", text)  # commands and file names are not measurements


def test_every_number_the_readme_quotes_is_in_the_report():
    quoted = NUMBER.findall(benchmark_text((ROOT / "README.md").read_text(encoding="utf-8")))
    assert len(quoted) > 20
    measured = set(NUMBER.findall(REPORT.read_text(encoding="utf-8")))
    missing = sorted(set(quoted) - measured)
    assert not missing, f"README numbers not in docs/benchmarks.md: {missing}"


def test_significant_figures():
    assert [sig(x) for x in (1708.4, 37.23, 5.0, 0.0029, 0.123456, 0)] == [
        "1708",
        "37.2",
        "5.00",
        "0.00290",
        "0.123",
        "0",
    ]
    assert sig(2.5e-5, 2) == "2.5e-05"
