"""Benchmark numbers name the commit they were measured on, and a report is never emptied.

The committed JSON must come from clean checkouts of full runs; ``shvis bench`` refuses a
full run on a checkout with uncommitted changes unless told ``--allow-dirty``; ``shvis bench
report`` refuses to replace a report's measured sections by "Not run.".
"""

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from shvis import cli
from shvis.bench import SUITES, common
from shvis.bench.report import ReportWouldLoseSuites, write_report

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "docs" / "benchmarks"


@pytest.mark.parametrize("suite", SUITES)
def test_every_committed_result_comes_from_a_clean_full_run(suite):
    data = json.loads((RESULTS / f"{suite}.json").read_text())
    commit = data["machine"]["commit"]
    assert len(commit) == 40 and all(c in "0123456789abcdef" for c in commit), (
        f"docs/benchmarks/{suite}.json was measured on {commit!r}, not a clean commit"
    )
    assert data.get("quick") is False, f"docs/benchmarks/{suite}.json is a --quick run"


def git(*args, cwd):
    subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True)


@pytest.fixture
def dirty_checkout(tmp_path, monkeypatch):
    """A git checkout with a committed file changed, standing in as the measured checkout."""
    repo = tmp_path / "checkout"
    repo.mkdir()
    git("init", "-q", cwd=repo)
    (repo / "code.py").write_text("x = 1\n")
    git("add", "code.py", cwd=repo)
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "c", cwd=repo)
    clean = common.git_commit(repo)
    (repo / "code.py").write_text("x = 2\n")
    monkeypatch.setattr(common, "CHECKOUT", repo)
    return clean


def test_a_full_run_on_a_dirty_checkout_is_refused(dirty_checkout, tmp_path, capsys):
    assert len(dirty_checkout) == 40
    assert common.git_commit() == dirty_checkout + "+dirty"
    out = tmp_path / "out"
    assert cli.main(["bench", "sh", "--out-dir", str(out)]) == 2
    err = capsys.readouterr().err
    assert "uncommitted changes" in err and "--allow-dirty" in err
    assert not out.exists()  # refused before anything ran


def test_a_benchmark_output_is_not_counted_as_a_change(tmp_path):
    repo = tmp_path / "checkout"
    (repo / "docs" / "benchmarks").mkdir(parents=True)
    (repo / "docs" / "benchmarks" / "sh.json").write_text("{}")
    git("init", "-q", cwd=repo)
    git("add", ".", cwd=repo)
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "c", cwd=repo)
    (repo / "docs" / "benchmarks" / "sh.json").write_text('{"new": 1}')
    assert not common.git_commit(repo).endswith("+dirty")


def test_a_report_is_not_replaced_by_an_emptier_one(tmp_path):
    results = tmp_path / "results"
    shutil.copytree(RESULTS, results, ignore=shutil.ignore_patterns("*.png"))
    report = tmp_path / "benchmarks.md"
    write_report(results, report)
    before = report.read_text()
    assert "Not run." not in before
    (results / "render.json").unlink()
    with pytest.raises(ReportWouldLoseSuites, match=r"render\.json"):
        write_report(results, report)
    assert report.read_text() == before
    # the CLI's message, exit 2, and the report as it was
    assert cli.main(["bench", "report", "--out-dir", str(tmp_path), "--report", str(report)]) == 2
    assert report.read_text() == before
