"""The committed benchmark report: generated from the committed JSON.

That the README quotes the JSON right is ``tests/test_readme_numbers.py``'s job.
"""

from pathlib import Path

from shvis.bench.report import build_report, sig

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "benchmarks"
REPORT = ROOT / "docs" / "benchmarks.md"


def test_the_report_regenerates_byte_for_byte_from_the_committed_json():
    assert build_report(RESULTS, REPORT) == REPORT.read_text(encoding="utf-8"), (
        "docs/benchmarks.md is not what `shvis bench report --out-dir docs/benchmarks` "
        "makes of the committed JSON: regenerate it, do not edit it"
    )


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
