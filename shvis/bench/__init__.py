"""``shvis.bench``: speed and accuracy measurements, each writing JSON and PNG charts.

One module per suite (:data:`SUITES`, ``shvis bench <suite>``); ratios are measured side by
side in one run (same process, same inputs) and nothing here is asserted by the test
suite. :mod:`~shvis.bench.report` builds ``docs/benchmarks.md`` from the committed JSON;
:mod:`~shvis.bench.common` holds the timing and chart helpers, :mod:`~shvis.bench.fuzz`
the seeded GUI fuzz driver of ``bench app --fuzz`` and :mod:`~shvis.bench.maps` the real
HDR maps from public packages that the lighting suites and tests judge models on.
"""

#: The suites in report order: each is the module ``shvis.bench.<suite>`` whose ``run`` writes
#: ``<suite>.json`` and its charts (``shvis bench <suite>``; :mod:`shvis.bench.report`).
SUITES: tuple[str, ...] = (
    "sh", "env", "bake", "render", "app", "hybrid", "accuracy", "scale", "memory", "keyframes",
    "dynamic", "turn",
)  # fmt: skip
