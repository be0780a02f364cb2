"""Texel-sampled shadows: the hybrid against the SH-free reference, shadowed.

Backs the README: on the demo scene under a real sunny map (Blender's sunrise world) the
hybrid is within 1 % mean of :func:`shvis.accuracy.reference_irradiance` (its noise taken
out), and its error stays flat (within 0.5 points, all under 1 %) as a synthetic sun's
glow widens from none to 25 degrees -- where one disc per light was 14 % off.
"""

import pytest

from shvis.bench.hybrid import glow_sweep


@pytest.mark.slow
def test_the_hybrid_stays_within_one_percent_as_the_glow_widens_and_on_a_real_map():
    result = glow_sweep(quick=False)
    errors = [row["hybrid"] for row in result["glow"]]
    assert max(errors) <= 0.01
    assert max(errors) - min(errors) <= 0.005
    assert all(row["hybrid"] < row["pure_sh"] / 3 for row in result["glow"])
    assert result["real_map"]["hybrid"] <= 0.01
