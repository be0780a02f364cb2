"""The hybrid on real HDR maps from public packages (fetched into the user cache).

Backs the README's hybrid sentences with their own bounds: over every public map of
:mod:`shvis.bench.maps`, unshadowed irradiance against the brute-force sum over every texel
(300 random normals), residual at lmax 2: the hybrid's mean error <= 0.6 %, its worst map
<= 2 %, and on no map worse than pure SH at the same lmax by more than 0.1 points.
"""

import pytest

from shvis.bench.hybrid import real_maps
from shvis.bench.maps import public_maps


@pytest.mark.slow
def test_there_are_thirty_public_maps_or_more():
    assert len(public_maps()) >= 30


@pytest.mark.slow
def test_the_hybrid_holds_on_every_real_map():
    result = real_maps(quick=False)
    at2 = result["summary"]["2"]
    assert at2["hybrid"]["mean"] <= 0.006
    assert at2["hybrid"]["worst"] <= 0.02
    assert at2["hybrid_worse_by_most"] <= 0.001
    assert at2["pure_sh"]["mean"] > 3 * at2["hybrid"]["mean"]  # the lights do the work
    at4 = result["summary"]["4"]
    assert at4["hybrid_worse_by_most"] <= 0.001
