"""shvis: a workbench for spherical-harmonics (SH) lighting.

Layers, each importing only the ones below it: ``shvis.sh`` (numpy math) →
``shvis.lighting`` (environments) → ``shvis.bake`` (meshes, Embree) →
``shvis.render`` (VTK/OpenGL) → ``shvis.app`` (Qt). Conventions live in
:mod:`shvis.sh.conventions` and ``docs/conventions.md``.
"""

__version__ = "0.1.0"
