"""``shvis.bench``: speed and accuracy measurements, each writing JSON and PNG charts.

Ratios that the issues set as goals are measured side by side in one run (same process,
same inputs); nothing here is asserted by the test suite.
"""

#: The suites in report order: each is the module ``shvis.bench.<suite>`` whose ``run`` writes
#: ``<suite>.json`` and its charts (``shvis bench <suite>``; :mod:`shvis.bench.report`).
SUITES: tuple[str, ...] = (
    "sh", "env", "bake", "render", "app", "hybrid", "accuracy", "scale", "memory", "keyframes",
    "dynamic",
)  # fmt: skip
