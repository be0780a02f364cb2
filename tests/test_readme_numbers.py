"""Every measured number in the README is the value its benchmark JSON holds.

The map is ``tests/readme_numbers.py``: each README phrase, with ``{}`` where a number
stands, names the JSON file and path of that number and how it is written. The oracle is
the committed JSON in ``docs/benchmarks/`` read directly (not the generated report), so a
README number changed by hand fails, and so does a re-measured JSON until the README
quotes it. Numbers that look measured but are not (settings, goals, closed forms, the
thesis' figures, claims held by tests) are exempted there by phrase, with the reason.
"""

from __future__ import annotations

import importlib.metadata
import json
import re
from collections.abc import Callable
from pathlib import Path

import pytest

from shvis.bench.report import pct
from tests.readme_numbers import EXEMPT, MACHINE, QUOTES, REASONS, Field, resolve

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
RESULTS = ROOT / "docs" / "benchmarks"

#: A number as a ``{}`` of a phrase takes it: digits, an optional sign, thousands commas,
#: decimals or an exponent, and the unit the formatters write after it.
QUANTITY = (
    r"[-+±]?\d+(?:,\d{3})*(?:\.\d+)?(?:e[-+]\d+)?"
    r"(?: ?(?:%|(?:ms|s|µs|GB|MB|points)(?!\w))|×|°|k(?!\w))?"
)
#: A machine figure as a ``{}`` of a machine phrase takes it: a CPU name, a version.
NAME = r"[\w.+-]+(?: [\w.+@()-]+)*?"
#: A number that looks measured: one with a unit, an exponent ``^x``, or any decimal.
MEASURED = re.compile(
    r"\^(?P<exp>\d+(?:\.\d+)?)"
    r"|(?<![\w.,^])(?P<num>[-+−±]?\d+(?:,\d{3})*(?:\.\d+)*)"
    r"(?P<unit> ?(?:%|×(?! ?\d)|°|(?:ms|s|µs|GB|MB|KB|fps|px|points|seconds|vertices)(?!\w))"
    r"|-vertex|[kM](?![\w.]))?"
)


def normalised(text: str) -> str:
    """Every run of whitespace as one space: phrases read across the README's line breaks."""
    return re.sub(r"\s+", " ", text).strip()


def prose_mask(text: str) -> str:
    """``text`` with fenced code, inline code and image links blanked (same length)."""
    for pattern in (r"```.*?```", r"`[^`]*`", r"!\[[^\]]*\]\([^)]*\)"):
        text = re.sub(pattern, lambda m: "\0" * len(m.group()), text, flags=re.S)
    return text


def phrase_regex(phrase: str, slot: str = QUANTITY) -> re.Pattern[str]:
    """``phrase`` as a regex, each ``{}`` a group matching ``slot``."""
    parts = normalised(phrase).split("{}")
    return re.compile(f"({slot})".join(re.escape(p) for p in parts))


def only_match(readme: str, phrase: str, slot: str = QUANTITY) -> re.Match[str]:
    found = list(phrase_regex(phrase, slot).finditer(readme))
    assert len(found) == 1, f"README phrase found {len(found)} times, not once: {phrase!r}"
    return found[0]


def describe(get: object) -> str:
    return get if isinstance(get, str) else getattr(get, "__name__", repr(get))


@pytest.fixture(scope="module")
def readme() -> str:
    return normalised(README.read_text(encoding="utf-8"))


def load(name: str) -> dict:
    path = RESULTS / name
    assert path.exists(), f"{path} is quoted by the README but does not exist"
    return json.loads(path.read_text(encoding="utf-8"))


def mismatches(readme: str, read: Callable[[str], dict] = load) -> list[str]:
    """Every quoted number that is not its JSON value (files by ``read``), one line each."""
    wrong = []
    for quote in QUOTES:
        data = read(quote.source)
        m = only_match(readme, quote.phrase)
        assert len(m.groups()) == len(quote.fields), f"{{}} and fields differ: {quote.phrase!r}"
        for i, field in enumerate(quote.fields):
            get = field.get
            value = resolve(data, get) if isinstance(get, str) else get(data)
            want = field.fmt(value)
            if m.group(i + 1) != want:
                wrong.append(
                    f"README {m.group(i + 1)!r} should be {want!r} "
                    f"({quote.source} {describe(get)}) in {quote.phrase!r}"
                )
    return wrong


def cited_sources() -> list[str]:
    return sorted({quote.source for quote in QUOTES})


def machine_mismatches(readme: str) -> list[str]:
    """Every machine or library figure that a cited JSON (or the installed package) denies."""
    wrong = []
    for entry in MACHINE:
        m = only_match(readme, entry.phrase, NAME)
        for i, field in enumerate(entry.fields):
            said = m.group(i + 1)
            recorded = {}
            for source in cited_sources():
                block = load(source)["machine"]
                value = (
                    resolve(block, field.get) if isinstance(field.get, str) else field.get(block)
                )
                if value is not None:
                    recorded[source] = field.fmt(value)
            if not recorded:  # a library no committed JSON records yet: what is installed
                name = describe(field.get).removeprefix("libraries.")
                recorded["installed"] = importlib.metadata.version(name)
            for where, value in recorded.items():
                if value != said:
                    wrong.append(
                        f"README {said!r} should be {value!r} ({where} machine "
                        f"{describe(field.get)}) in {entry.phrase!r}"
                    )
    return wrong


def test_every_quoted_number_is_its_json_value(readme):
    assert len(QUOTES) > 40
    wrong = mismatches(readme)
    assert not wrong, "README numbers that are not what the JSON says:\n" + "\n".join(wrong)


def test_the_machine_and_library_versions_are_those_measured_on(readme):
    wrong = machine_mismatches(readme)
    assert not wrong, "README machine figures not in the JSON:\n" + "\n".join(wrong)


def test_every_exemption_is_one_phrase_with_a_reason_and_its_test(readme):
    for entry in EXEMPT:
        assert entry.reason in REASONS, f"unknown reason {entry.reason!r} for {entry.phrase!r}"
        assert readme.count(normalised(entry.phrase)) == 1, (
            f"exempt phrase not found exactly once in the README: {entry.phrase!r}"
        )
        assert (entry.test is not None) == (entry.reason == "test-bound"), entry.phrase
        if entry.test:
            path, name = entry.test.split("::")
            assert f"def {name}(" in (ROOT / path).read_text(encoding="utf-8"), (
                f"{entry.phrase!r} is held by {entry.test}, which does not exist"
            )


def measured_looking(text: str) -> list[re.Match[str]]:
    """The numbers of ``text``'s prose with a unit, an exponent or decimals (no bare integer:
    a count or a label)."""
    return [
        m
        for m in MEASURED.finditer(prose_mask(text))
        if m.group("exp") is not None or m.group("unit") or "." in m.group("num")
    ]


def unaccounted(readme: str) -> list[str]:
    """The measured-looking numbers of the README's prose that no entry covers."""
    covered: list[tuple[int, int]] = []
    for entry in (*QUOTES, *MACHINE):
        m = only_match(readme, entry.phrase, QUANTITY if entry in QUOTES else NAME)
        covered += [m.span(i + 1) for i in range(len(entry.fields))]
    for entry in EXEMPT:  # a missing one is the exemption test's failure, not this one's
        start = readme.find(normalised(entry.phrase))
        if start >= 0:
            covered.append((start, start + len(normalised(entry.phrase))))
    loose = []
    for m in measured_looking(readme):
        lo, hi = m.span("exp" if m.group("exp") is not None else "num")
        if not any(a <= lo and hi <= b for a, b in covered):
            loose.append(f"{m.group()!r} in …{readme[max(0, lo - 60) : hi + 20]}…")
    return loose


def test_every_measured_looking_number_is_quoted_or_exempt(readme):
    loose = unaccounted(readme)
    assert not loose, (
        "README numbers that tests/readme_numbers.py neither quotes from a JSON nor exempts:\n"
        + "\n".join(loose)
    )


def test_the_scan_sees_units_exponents_and_decimals_but_not_code():
    text = "a 4.28 s b 92 % c 0.764× d vertices^1.07 e 2.0.4 f 32k g `9.9 ms` h 1280 × 720 i 7"
    found = [m.group() for m in measured_looking(text)]
    assert found == ["4.28 s", "92 %", "0.764×", "^1.07", "2.0.4", "32k"]


def test_a_changed_readme_number_and_a_changed_json_value_are_caught(readme):
    """The guard itself: the bake's share of the bare rate (92 % when written) changed in
    the README fails, and so does the same value changed in a re-measured JSON."""
    path = "rates.rows[threads=2].fraction_of_bare"
    quote = next(q for q in QUOTES if q.fields[0].get == path)
    bake = load("bake.json")
    measured = resolve(bake, path)
    m = only_match(readme, quote.phrase)
    assert m.group(1) == pct(measured)
    edited = readme[: m.start(1)] + pct(measured + 0.03) + readme[m.end(1) :]
    assert mismatches(readme) == []
    assert any(f"{pct(measured + 0.03)!r} should be {pct(measured)!r}" in line
               for line in mismatches(edited))  # fmt: skip
    next(r for r in bake["rates"]["rows"] if r["threads"] == 2)["fraction_of_bare"] += 0.03
    remeasured = mismatches(readme, lambda name: bake if name == "bake.json" else load(name))
    assert any(f"{pct(measured)!r} should be {pct(measured + 0.03)!r}" in line
               for line in remeasured)  # fmt: skip


def test_field_paths_read_lists_selectors_and_dotted_keys():
    data = {"a": [{"k": 1, "v": "x"}, {"k": 2, "v": "y"}], "b.c": {"d": [5, 6]}}
    assert resolve(data, "a[k=2].v") == "y"
    assert resolve(data, "a[-1].k") == 2
    assert resolve(data, '["b.c"].d[0]') == 5
    with pytest.raises(KeyError):
        resolve(data, "a[k=3].v")
    assert Field("a", str).fmt(3) == "3"
