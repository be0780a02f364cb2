"""``shvis.bench``: speed and accuracy measurements, each writing JSON and PNG charts.

Ratios that the issues set as goals are measured side by side in one run (same process,
same inputs); nothing here is asserted by the test suite.
"""
