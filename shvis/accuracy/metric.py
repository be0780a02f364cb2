"""The vocabulary of the accuracy figures: the error metrics and the plan's sample sizes.

No imports beyond the standard library, so that the command line can name them in its
help without loading the numerics.
"""

from __future__ import annotations

from enum import StrEnum


class Metric(StrEnum):
    """Which relative error a tolerance bounds (fractions: 0.01 = 1 %).

    ``mean``: a vertex's irradiance error over the *mean* reference irradiance of all
    vertices (a dark vertex counts by its absolute error, so shadows weigh little).
    ``vertex``: over the vertex's *own* reference irradiance, floored at
    :data:`VERTEX_FLOOR` of the mean (what a user looking at a shadow sees).
    """

    MEAN = "mean"
    VERTEX = "vertex"


#: The metrics by name, for the command line's choices.
METRICS = tuple(m.value for m in Metric)
#: The ``vertex`` metric's floor: a vertex darker than this fraction of the mean reference
#: irradiance is judged relative to the floor (a black vertex would divide by zero).
VERTEX_FLOOR = 0.05
#: Vertices the plan judges by default, and when a p99 is bounded: 256 samples cannot bound
#: a 99th percentile from above (the 95 % interval's top rank is past the sample), 1024 can.
SAMPLE = 256
P99_SAMPLE = 1024
