"""``shvis.shading``: what a picture shows -- the display state, CPU shading, neighbours.

:class:`~shvis.shading.display.DisplayState` (one frozen state for every mesh and the
sky: mode, lmax, exposure, tone curve, AO power) says what is drawn; :mod:`~shvis.shading.shade`
computes it on the CPU from a :class:`~shvis.bake.baked.BakedMesh` and the light's SH
(the reference the GPU path is tested against); :mod:`~shvis.shading.neighbours` gives
each mesh the SH of the others it sees. Arrays: radiance (N, 3) float64, linear RGB.
Nothing here touches OpenGL or Qt.
"""
