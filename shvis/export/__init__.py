"""Baked lighting out of shvis: a baked mesh's lit colours, transfer and light as glTF.

:mod:`~shvis.export.baked_light` computes what goes out (CPU, as the renderer's reference
does); :mod:`~shvis.export.gltf` writes it as a ``.glb``. ``examples/web/`` shows such a
file in three.js and relights it from the transfer.
"""
