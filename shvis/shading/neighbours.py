"""What each object sees of the others: a per-object local environment, as SH, per frame.

Thesis 3.2 and Sloan et al. 2002: every frame in which something moved, each lit object
gets a low-resolution cube map of its surroundings taken from its origin with itself
hidden, projected to SH with precomputed texel bases and added to the far environment.

How the cube map is made here: **ray-cast with Embree**, not rendered by VTK. Each
:class:`Body` keeps one Embree scene of its mesh in its own object frame, built once; the
texel rays of another body's cube map are moved into that frame (``o' = R^T (o - t)``,
``d' = R^T d``: a rigid move keeps the hit distance), so moving an object rebuilds no BVH
and hiding the viewing object is simply not asking its scene. A hit's radiance is that
body's own SH shading at the hit point -- ``albedo * sum_i L'_i T_i`` with ``T`` its baked
transfer mixed barycentrically from the hit triangle's vertices and ``L'`` the far light in
its frame, the very colours the view draws (one bounce: the neighbours are lit by the far
environment). Emitters (:class:`~shvis.lighting.local.SphereLight`, ``RectLight``) are hit
analytically. Why not VTK: six offscreen renders per object per frame into float targets,
read back, cost more on llvmpipe than the 1.5k rays of a 16^2 map, and the shaders would
have to be re-run without tone mapping; the rays reuse what the bake already holds.

The local environment of body ``j`` is the far SH plus the change of what it sees:

``L_j = L_far + sum_t hit_t (L_hit(d_t) - L_far(d_t)) Y(d_t) Omega_t``

(``Omega_t``: the texel's exact solid angle), so texels that see only sky add nothing and
the far map keeps its full band limit. All SH are world-frame (n, 3) RGB.

Mirror objects also get :func:`neighbour_view`: the same rays at lat-long texels of a
small map, what they hit and where, so reflections show the neighbours (and the lamp)
over the far map -- from the object's origin, as the thesis' cube map: right for
neighbours farther than the object is big, parallax-wrong closer.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pyvista as pv

from shvis.bake.baked import BakedMesh
from shvis.lighting.frames import cube_directions, latlong_directions
from shvis.lighting.local import NearLight, RectLight, SphereLight
from shvis.lighting.projection import cube_weighted_basis
from shvis.mesh.rays import RayScene
from shvis.sh import n_coeffs, rotate, rotation_blocks
from shvis.sh.basis import eval_basis

#: Cube-map face size [SKS02] suggests, and the default.
FACE_SIZE = 16
#: Rows of the lat-long map of what a mirror object sees of its neighbours.
VIEW_HEIGHT = 32


@functools.lru_cache(maxsize=16)
def texel_tables(face_size: int, lmax: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(directions (T, 3), Y (T, n), Y * Omega (T, n))`` of a cube map's texels, cached.

    ``T = 6 face_size^2``; texel centres and exact solid angles as
    :func:`shvis.lighting.projection.project_cube` uses them.
    """
    dirs = np.ascontiguousarray(cube_directions(face_size).reshape(-1, 3))
    weighted = cube_weighted_basis.__wrapped__(face_size, lmax)  # own cache: small sizes
    return dirs, eval_basis(dirs, lmax), weighted


@dataclass(eq=False)
class Body:
    """One object: its baked mesh (object frame), albedo and pose ``x_world = R x + t``.

    ``clear`` (F,) marks faces the others see through (glass parts): they are left out of
    its scene.
    """

    baked: pv.PolyData
    albedo: np.ndarray = field(default_factory=lambda: np.full(3, 0.8))
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    clear: np.ndarray | None = None
    scene: RayScene | None = field(init=False, repr=False)
    faces: np.ndarray = field(init=False, repr=False)
    transfer: np.ndarray = field(init=False, repr=False)
    local_origin: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.albedo = np.broadcast_to(np.asarray(self.albedo, float), (3,)).copy()
        self.rotation = np.asarray(self.rotation, dtype=np.float64)
        self.translation = np.asarray(self.translation, dtype=np.float64)
        points = np.asarray(self.baked.points, dtype=np.float64)
        faces = np.asarray(self.baked.regular_faces, dtype=np.int64)
        self.faces = faces if self.clear is None else faces[~np.asarray(self.clear, bool)]
        self.scene = RayScene(points, self.faces) if len(self.faces) else None
        self.transfer = np.asarray(BakedMesh.from_polydata(self.baked).transfer, dtype=np.float64)
        self.local_origin = 0.5 * (points.min(axis=0) + points.max(axis=0))

    @property
    def origin(self) -> np.ndarray:
        """Where this body's cube map is taken: its bounding-box centre, world frame."""
        return self.rotation @ self.local_origin + self.translation

    def move(self, rotation: np.ndarray | None = None, translation=None) -> None:
        """Set the pose (None keeps a part); nothing is rebuilt."""
        if rotation is not None:
            self.rotation = np.asarray(rotation, dtype=np.float64)
        if translation is not None:
            self.translation = np.asarray(translation, dtype=np.float64)

    def hit(self, origin: np.ndarray, dirs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World rays from ``origin`` along ``dirs`` (T, 3): distance (inf: miss), triangle.

        Also returns the barycentrics as the columns of the second array: ``(prim, u, v)``.
        """
        if self.scene is None:  # all clear: nothing to hit
            return np.full(len(dirs), np.inf), np.zeros((len(dirs), 3))
        o = self.rotation.T @ (origin - self.translation)
        d = dirs @ self.rotation  # rows R^T d
        res = self.scene.intersect(np.broadcast_to(o, d.shape), d)
        prim = np.asarray(res["primID"])
        distance = np.where(prim >= 0, np.asarray(res["tfar"], dtype=np.float64), np.inf)
        return distance, np.stack(
            [prim.astype(np.float64), np.asarray(res["u"]), np.asarray(res["v"])], axis=1
        )

    def radiance(self, hits: np.ndarray, far_light: np.ndarray) -> np.ndarray:
        """Exitant radiance (H, 3) at ``hits`` (rows ``prim, u, v``) under the far light.

        ``albedo * sum_i L'_i T_i`` with ``L' = rotate(L_far, R^T)``, ``T`` mixed from the
        hit triangle's vertices.
        """
        n = min(len(far_light), self.transfer.shape[1])
        lmax = int(round(np.sqrt(n))) - 1
        local = rotate(far_light[:n], None, blocks=rotation_blocks(self.rotation.T, lmax))
        tri = self.faces[hits[:, 0].astype(np.int64)]
        u, v = hits[:, 1:2], hits[:, 2:3]
        t = self.transfer[:, :n]
        mixed = (1 - u - v) * t[tri[:, 0]] + u * t[tri[:, 1]] + v * t[tri[:, 2]]
        return self.albedo * (mixed @ local)

    def close(self) -> None:
        """Release the Embree scene."""
        if self.scene is not None:
            self.scene.close()


def _emitter_hit(
    light: NearLight, origin: np.ndarray, dirs: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Distance (T,) along unit ``dirs`` to the emitter (inf: missed), and its radiance.

    A window is one-sided: seen from behind it is a dark panel (radiance 0).
    """
    if isinstance(light, RectLight):
        facing = dirs @ light.normal
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((light.position - origin) @ light.normal) / facing
        at = origin + np.where(np.isfinite(t), t, 0.0)[:, None] * dirs - light.position
        inside = (np.abs(at @ light.u) <= light.u @ light.u) & (
            np.abs(at @ light.v) <= light.v @ light.v
        )
        distance = np.where(np.isfinite(t) & (t > 0) & inside, t, np.inf)
        lit = (facing < 0)[:, None] * light.radiance[None, :]  # its front faces the ray
        return distance, lit
    return _sphere_distance(light, origin, dirs), np.broadcast_to(light.radiance, dirs.shape)


def _sphere_distance(light: SphereLight, origin: np.ndarray, dirs: np.ndarray) -> np.ndarray:
    """Distance (T,) along unit ``dirs`` from ``origin`` to the sphere's near side (inf)."""
    oc = light.position - origin
    along = dirs @ oc
    disc = along**2 - (oc @ oc - light.radius**2)
    near = along - np.sqrt(np.maximum(disc, 0.0))
    return np.where((disc >= 0) & (near > 0), near, np.inf)


def seen_radiance(
    origin: np.ndarray,
    dirs: np.ndarray,
    bodies: Sequence[Body],
    skip: int | None,
    far_light: np.ndarray,
    emitters: Sequence[NearLight] = (),
) -> tuple[np.ndarray, np.ndarray]:
    """What rays from ``origin`` along ``dirs`` (T, 3) see first: radiance (T, 3), hit (T,).

    The bodies (all but ``skip``) and the emitters; ``hit`` marks the rays that hit.
    """
    nearest = np.full(len(dirs), np.inf)
    radiance = np.zeros((len(dirs), 3))
    for k, body in enumerate(bodies):
        if k == skip:
            continue
        distance, hits = body.hit(origin, dirs)
        closer = distance < nearest
        if closer.any():
            nearest[closer] = distance[closer]
            radiance[closer] = body.radiance(hits[closer], far_light)
    for light in emitters:
        distance, shines = _emitter_hit(light, origin, dirs)
        closer = distance < nearest
        nearest[closer] = distance[closer]
        radiance[closer] = shines[closer]
    return radiance, np.isfinite(nearest)


def local_environment(
    index: int,
    bodies: Sequence[Body],
    far_light: np.ndarray,
    lmax: int,
    face_size: int = FACE_SIZE,
    emitters: Sequence[NearLight] = (),
) -> np.ndarray:
    """The change (n, 3) that the others and the emitters make to what body ``index`` sees.

    World frame, ``n = (lmax+1)^2``; add it to the far light (module docstring).
    ``far_light`` has at least n coefficients.
    """
    n = n_coeffs(lmax)
    far = np.asarray(far_light, dtype=np.float64)[:n]
    dirs, basis, weighted = texel_tables(face_size, lmax)
    radiance, hit = seen_radiance(bodies[index].origin, dirs, bodies, index, far, emitters)
    seen = np.flatnonzero(hit)
    if len(seen) == 0:
        return np.zeros((n, 3))
    change = radiance[seen] - basis[seen] @ far
    return weighted[seen].T @ change


def neighbour_view(
    index: int,
    bodies: Sequence[Body],
    far_light: np.ndarray,
    height: int = VIEW_HEIGHT,
    emitters: Sequence[NearLight] = (),
) -> np.ndarray:
    """What body ``index`` sees of the others and the emitters, for its reflections.

    A world-frame lat-long map (``height`` x ``2 height``, rows top-down, the convention of
    :func:`shvis.lighting.frames.latlong_directions`) of RGBA float32, **premultiplied**:
    ``rgb = alpha * radiance``, ``alpha`` 1 where a texel's ray from the body's origin hits
    something and 0 where it sees the far map -- so a mirror shows ``L_env (1 - alpha) +
    rgb`` with both bilinearly filtered alike (GPU and CPU).
    """
    dirs = latlong_directions(height, 2 * height).reshape(-1, 3)
    radiance, hit = seen_radiance(bodies[index].origin, dirs, bodies, index, far_light, emitters)
    alpha = hit.astype(np.float64)
    rgba = np.concatenate([radiance * alpha[:, None], alpha[:, None]], axis=1)
    return rgba.reshape(height, 2 * height, 4).astype(np.float32)


def local_environments(
    bodies: Sequence[Body],
    far_light: np.ndarray,
    lmax: int,
    face_size: int = FACE_SIZE,
    emitters: Sequence[NearLight] = (),
) -> list[np.ndarray]:
    """:func:`local_environment` of every body (the work of one frame)."""
    return [
        local_environment(i, bodies, far_light, lmax, face_size, emitters)
        for i in range(len(bodies))
    ]
