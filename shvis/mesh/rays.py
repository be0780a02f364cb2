"""Rays into a mesh: the one Embree scene wrapper and the one ray-origin rule.

Every ray caster (the bake, the reference, lights' visibility, orientation) builds its
scene with :class:`RayScene` and starts its rays at :func:`surface_origins`:
``p + offset * diag * n`` -- points (N, 3) lifted along their unit normals by ``offset``
(a fraction of the bounding-box diagonal ``diag``, :func:`bbox_diagonal`), which keeps a
ray off the faces it leaves.

Embree through embreex, with the conventions spelled out:

embreex' ``run(..., query="OCCLUDED")`` returns 0 for an occluded ray and -1 for a free
one (``astype(bool)`` inverts that); :func:`RayScene.occluded` returns a plain boolean
"blocked". Embree intersects both sides of every triangle (no back-face culling): a ray
leaving an open mesh through its inside hits the back of a face and counts as occluded.
embreex releases the GIL during queries, so several threads trace in parallel.

``robust`` (the default) keeps Embree's robust mode: watertight triangle tests, so no ray
slips through an edge two triangles share. ``robust=False`` traces about a fifth faster
(``shvis bench bake`` measures both on a bake's rays), but rays aimed at an edge or a
vertex may pass through: from the centre of an icosphere, 6 % of the rays aimed exactly at
its edge midpoints (robust: none) and 20 % of those at its vertices (robust: 0.8 %) got
out (embreex 4.4), and parallel rays lined up with two aligned grids leak through the
upper one's vertices. Only rays in generic directions from generic points -- a bake's
turned hemisphere patterns -- use it (:func:`shvis.bake.ray_plan.hemisphere_scene`); a
light sends parallel rays, so its shadows keep the robust mode.

All scenes share one Embree device, created on first use, and building or releasing a
scene holds a lock: a device per scene, created and destroyed from different threads
(GUI bakes run in a QThread), crashed Embree in the workbench tests.
"""

from __future__ import annotations

import threading

import numpy as np
from embreex import rtcore
from embreex import rtcore_scene as rtcs
from embreex.mesh_construction import TriangleMesh

_SCENE_LOCK = threading.Lock()
_DEVICE: list = []


def _device():
    """The process-wide Embree device (call with the lock held)."""
    if not _DEVICE:
        _DEVICE.append(rtcore.EmbreeDevice())
    return _DEVICE[0]


def bbox_diagonal(points: np.ndarray) -> float:
    """Length of the bounding-box diagonal of ``points`` (N, 3); 1.0 where it is 0."""
    points = np.asarray(points, dtype=np.float64)
    return (float(np.linalg.norm(np.ptp(points, axis=0))) if len(points) else 0.0) or 1.0


def surface_origins(
    points: np.ndarray, normals: np.ndarray, offset: float, diagonal: float
) -> np.ndarray:
    """Ray origins (N, 3) float64: ``points + offset * diagonal * normals``.

    ``offset`` is in units of ``diagonal`` (the mesh's :func:`bbox_diagonal`, or the scale
    a caller names); ``normals`` (N, 3) are unit vectors (or zero: the point itself).
    """
    return np.asarray(points, dtype=np.float64) + offset * diagonal * np.asarray(normals)


class RayScene:
    """A committed Embree scene of one triangle mesh (float32 copies of the arrays).

    ``robust``: Embree's robust mode (watertight; see the module docstring).
    """

    def __init__(self, points: np.ndarray, faces: np.ndarray, robust: bool = True) -> None:
        self._vertices = np.ascontiguousarray(points, dtype=np.float32)
        self._indices = np.ascontiguousarray(faces, dtype=np.int32)
        with _SCENE_LOCK:
            self._scene = rtcs.EmbreeScene(_device(), robust=robust)
            self._mesh = TriangleMesh(self._scene, self._vertices, self._indices)

    def close(self) -> None:
        """Release the Embree scene now (idempotent)."""
        with _SCENE_LOCK:
            self._mesh = None
            self._scene = None

    def __del__(self) -> None:
        if getattr(self, "_scene", None) is not None:
            self.close()

    def occluded(
        self, origins: np.ndarray, dirs: np.ndarray, tfar: np.ndarray | None = None
    ) -> np.ndarray:
        """Boolean (N,): True where the ray from ``origins`` along ``dirs`` hits anything.

        ``tfar`` (N,): hits farther along the ray than this (in units of ``dirs``) do not
        count (a light at that distance); default: unbounded.
        """
        extra = {} if tfar is None else {"dists": np.ascontiguousarray(tfar, dtype=np.float32)}
        hit = self._scene.run(_rows(origins), _rows(dirs), query="OCCLUDED", **extra)
        return np.asarray(hit) != -1

    def intersect(self, origins: np.ndarray, dirs: np.ndarray) -> dict[str, np.ndarray]:
        """First hits: ``primID`` (-1: miss), barycentrics ``u, v``, ``tfar``, geometric ``Ng``."""
        return self._scene.run(_rows(origins), _rows(dirs), output=1)


def _rows(vectors: np.ndarray) -> np.ndarray:
    """(N, 3) float32 as embreex reads it: any strides (its loop indexes the buffer)."""
    vectors = np.asarray(vectors, dtype=np.float32)
    if vectors.ndim != 2 or vectors.shape[1] != 3:
        raise ValueError(f"expected (N, 3) vectors, got shape {vectors.shape}")
    return vectors
