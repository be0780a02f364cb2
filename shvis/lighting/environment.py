"""``Environment``: radiance on the sphere from an HDR image, with an orientation.

An environment holds its image in one of two parametrisations -- ``"latlong"`` (H, W, 3)
or ``"cube"`` (6, S, S, 3), both in the image frame of :mod:`shvis.lighting.frames` -- and
an ``orientation`` R (3 x 3, proper): a direction ``d_img`` of the image is the world
direction ``R d_img``. ``up="z"`` data gets ``R = UP_Z_ROTATION``; ``rotated(Q)`` gives
``Q R``. Radiance is linear RGB (no sRGB decoding of float data).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from enum import StrEnum
from pathlib import Path

import numpy as np

from shvis.lighting.frames import (
    FACE_NAMES,
    UP_Z_ROTATION,
    UpAxis,
    cube_directions,
    cube_face_size_for,
    cube_texel_solid_angles,
    latlong_directions,
    latlong_row_solid_angles,
)
from shvis.lighting.hdr_io import BadPixels, clean_pixels, read_image, write_exr
from shvis.lighting.layouts import LAYOUTS, assemble_faces, detect_layout, split_faces
from shvis.lighting.projection import project_cube, project_latlong, project_latlong_dense
from shvis.lighting.sampling import cube_lookup, latlong_lookup, pad_cube, pad_latlong
from shvis.sh import project, rotate
from shvis.sh.conventions import check_dirs, check_lmax, check_rotation
from shvis.sh.sampling import sample_sphere

PROJECTION_METHODS = ("quadrature", "fejer", "dense", "montecarlo", "stratified", "fibonacci")


class EnvironmentKind(StrEnum):
    """An environment's parametrisation (string values: :attr:`Environment.kind`, the CLI's)."""

    CUBE = "cube"
    LATLONG = "latlong"


KINDS: tuple[str, ...] = tuple(kind.value for kind in EnvironmentKind)


@dataclass(frozen=True, eq=False, repr=False)
class Environment:
    """HDR radiance on the sphere.

    Attributes
    ----------
    kind : {"latlong", "cube"}
        Parametrisation of ``data``.
    data : ndarray, float32
        (H, W, 3) lat-long (W = 2 H) or (6, S, S, 3) cube faces, linear RGB radiance.
    orientation : (3, 3) ndarray
        World direction = ``orientation @ image direction``.
    source : str
        Where it came from (file name or a description), used in messages.
    bad_pixels : BadPixels
        NaN/Inf/negative values clamped on load.
    """

    kind: str
    data: np.ndarray
    orientation: np.ndarray = field(default_factory=lambda: np.eye(3))
    source: str = "<array>"
    bad_pixels: BadPixels = field(default_factory=BadPixels)

    def __repr__(self) -> str:
        shape = "x".join(str(d) for d in self.data.shape[:-1])
        turned = "" if np.allclose(self.orientation, np.eye(3)) else ", rotated"
        return f"Environment({self.kind} {shape}, {self.source!r}{turned})"

    def __post_init__(self) -> None:
        if self.kind == EnvironmentKind.LATLONG:
            ok = (
                self.data.ndim == 3
                and self.data.shape[2] == 3
                and (self.data.shape[1] == 2 * self.data.shape[0])
            )
        elif self.kind == EnvironmentKind.CUBE:
            ok = (
                self.data.ndim == 4
                and self.data.shape[0] == 6
                and (self.data.shape[1] == self.data.shape[2])
                and self.data.shape[3] == 3
            )
        else:
            raise ValueError(f"kind must be 'latlong' or 'cube', got {self.kind!r}")
        if not ok or 0 in self.data.shape:
            raise ValueError(f"{self.source}: bad {self.kind} data shape {self.data.shape}")
        check_rotation(self.orientation, "orientation")

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_array(
        cls, rgb: np.ndarray, layout: str | None = None, up: str = "y", source: str = "<array>"
    ) -> Environment:
        """An environment from an in-memory image in any layout (detected when None).

        ``rgb`` is (H, W, 3) in a layout of :mod:`shvis.lighting.layouts` or (6, S, S, 3)
        faces (``layout="faces"``). Bad pixels are clamped with a warning.
        """
        arr = np.asarray(rgb)
        if layout == "faces" or (layout is None and arr.ndim == 4):
            data, bad = clean_pixels(arr, source)
            kind = "cube"
        else:
            if arr.ndim != 3 or arr.shape[2] != 3:
                raise ValueError(f"{source}: need an (H, W, 3) RGB image, got {arr.shape}")
            if layout is None:
                try:
                    layout = detect_layout(arr.shape[0], arr.shape[1])
                except ValueError as exc:  # say which file
                    raise ValueError(f"{source}: {exc}") from None
            if layout not in LAYOUTS:
                raise ValueError(
                    f"{source}: unknown layout {layout!r}; choose one of "
                    f"{', '.join((*LAYOUTS, 'faces'))}"
                )
            data, bad = clean_pixels(arr, source)
            if layout == "latlong":
                kind = "latlong"
                if data.shape[1] != 2 * data.shape[0]:
                    raise ValueError(
                        f"{source}: a lat-long map needs a 2:1 aspect, got "
                        f"{data.shape[1]} x {data.shape[0]}"
                    )
            else:
                kind, data = "cube", split_faces(data, layout)
        return cls(
            kind, np.ascontiguousarray(data, dtype=np.float32), _up_rotation(up), source, bad
        )

    @classmethod
    def load(
        cls,
        path: Path | str | Sequence[Path | str],
        layout: str | None = None,
        part: int | str | None = None,
        up: str = "y",
    ) -> Environment:
        """Load an EXR or Radiance ``.hdr`` environment (or six face files in face order).

        A path containing ``{face}`` expands to the six faces ``px nx py ny pz nz``.
        """
        if isinstance(path, (str, Path)) and "{face}" in str(path):
            path = [str(path).format(face=f) for f in ("px", "nx", "py", "ny", "pz", "nz")]
        if isinstance(path, (list, tuple)):
            if len(path) != 6:
                raise ValueError(
                    f"a cube map from files needs 6 faces "
                    f"({', '.join(FACE_NAMES)}), got {len(path)}"
                )
            faces = [read_image(p, part=part) for p in path]
            shapes = {f.shape for f in faces}
            if len(shapes) != 1 or faces[0].shape[0] != faces[0].shape[1]:
                raise ValueError(f"cube faces must be equal squares, got shapes {sorted(shapes)}")
            return cls.from_array(np.stack(faces), layout="faces", up=up, source=str(path[0]))
        rgb = read_image(path, part=part)
        return cls.from_array(rgb, layout=layout, up=up, source=str(path))

    # ------------------------------------------------------------------ geometry
    def rotated(self, R: np.ndarray) -> Environment:
        """The same image turned by ``R`` in the world: orientation ``R @ orientation``."""
        return replace(self, orientation=check_rotation(R) @ self.orientation)

    @property
    def resolution(self) -> tuple[int, int]:
        """(width, height) of the lat-long map, or (S, S) of one cube face."""
        if self.kind == "latlong":
            return self.data.shape[1], self.data.shape[0]
        return self.data.shape[1], self.data.shape[1]

    @functools.cached_property
    def _padded(self) -> np.ndarray:
        return pad_latlong(self.data) if self.kind == "latlong" else pad_cube(self.data)

    def radiance(self, dirs: np.ndarray) -> np.ndarray:
        """Bilinear radiance (N, 3) float64 at world directions (N, 3), seamless everywhere."""
        local = check_dirs(dirs) @ self.orientation  # rows: R^T d
        if self.kind == "latlong":
            return latlong_lookup(self._padded, local).astype(np.float64)
        return cube_lookup(self._padded, local)

    def texels(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every texel: world directions (M, 3), exact solid angles (M,), radiance (M, 3)."""
        if self.kind == "latlong":
            h, w = self.data.shape[:2]
            dirs = latlong_directions(h, w).reshape(-1, 3)
            omega = np.repeat(latlong_row_solid_angles(h, w), w)
        else:
            size = self.data.shape[1]
            dirs = cube_directions(size).reshape(-1, 3)
            omega = np.tile(cube_texel_solid_angles(size).reshape(-1), 6)
        return dirs @ self.orientation.T, omega, self.data.reshape(-1, 3).astype(np.float64)

    # ------------------------------------------------------------------ conversion
    def to_latlong(self, width: int | None = None) -> Environment:
        """Resampled (bilinear) to a lat-long map of ``width`` (default: 4 x face size)."""
        width = width or (self.data.shape[1] if self.kind == "latlong" else 4 * self.data.shape[1])
        if width < 4 or width % 2:
            raise ValueError(f"lat-long width must be even and >= 4, got {width}")
        dirs = latlong_directions(width // 2, width).reshape(-1, 3)
        rgb = self._image_radiance(dirs).reshape(width // 2, width, 3)
        return replace(self, kind="latlong", data=rgb.astype(np.float32), bad_pixels=BadPixels())

    def to_cubemap(self, face: int | None = None) -> Environment:
        """Resampled to a cube map with faces of ``face`` texels (default: thesis eq. 6.1)."""
        if face is None:
            face = (
                cube_face_size_for(self.resolution[0])
                if self.kind == "latlong"
                else (self.data.shape[1])
            )
        if face < 1:
            raise ValueError(f"cube face size must be >= 1, got {face}")
        dirs = cube_directions(face).reshape(-1, 3)
        rgb = self._image_radiance(dirs).reshape(6, face, face, 3)
        return replace(self, kind="cube", data=rgb.astype(np.float32), bad_pixels=BadPixels())

    def _image_radiance(self, local_dirs: np.ndarray) -> np.ndarray:
        if self.kind == "latlong":
            return latlong_lookup(self._padded, local_dirs)
        return cube_lookup(self._padded, local_dirs)

    def save(self, path: Path | str, layout: str = "latlong") -> Path:
        """Write as EXR in ``layout`` (any of :data:`LAYOUTS`), atomically.

        The orientation is not stored in the file: the pixels are written in the image frame.
        """
        if layout == "latlong":
            env = self if self.kind == "latlong" else self.to_latlong()
            return write_exr(path, env.data)
        env = self if self.kind == "cube" else self.to_cubemap()
        return write_exr(path, assemble_faces(env.data, layout))

    # ------------------------------------------------------------------ SH
    def project(
        self, lmax: int, method: str = "quadrature", n: int | None = None, seed: int | None = None
    ) -> np.ndarray:
        """World-frame SH coefficients (n^2, 3) of the radiance.

        ``"quadrature"``: every texel with its exact solid angle (separable for lat-long).
        ``"fejer"``: lat-long rows weighted by Fejer's rule, exact for band-limited maps.
        ``"dense"``: the texel x coefficient product (lat-long), a reference.
        ``"montecarlo"``, ``"stratified"``, ``"fibonacci"``: ``n`` bilinear samples (the
        thesis' sampled method, weights 4 pi / N).
        """
        lmax = check_lmax(lmax)
        if method == "quadrature":
            local = (
                project_latlong(self.data, lmax)
                if self.kind == "latlong"
                else (project_cube(self.data, lmax))
            )
        elif method == "fejer":
            if self.kind != "latlong":
                raise ValueError(f"{self.source}: method 'fejer' needs a lat-long map")
            local = project_latlong(self.data, lmax, rule="fejer")
        elif method == "dense":
            local = project_latlong_dense(
                self.to_latlong().data if self.kind == "cube" else self.data, lmax
            )
        elif method in ("montecarlo", "stratified", "fibonacci"):
            scheme = "uniform" if method == "montecarlo" else method
            dirs, weights = sample_sphere(scheme, n or 10_000, seed=seed)
            return project(self.radiance(dirs), dirs, weights, lmax)
        else:
            raise ValueError(
                f"unknown projection method {method!r}; choose one of "
                f"{', '.join(PROJECTION_METHODS)}"
            )
        return rotate(local, self.orientation)

    def statistics(self) -> dict[str, float]:
        """Luminance statistics: min, max, mean (solid-angle weighted), dynamic range (stops)."""
        _, omega, rgb = self.texels()
        lum = rgb @ np.array([0.2126, 0.7152, 0.0722])
        positive = lum[lum > 0]
        dr = float(np.log2(positive.max() / positive.min())) if positive.size else 0.0
        return {
            "min": float(lum.min()),
            "max": float(lum.max()),
            "mean": float((lum * omega).sum() / omega.sum()),
            "dynamic_range_stops": dr,
        }


def _up_rotation(up: str) -> np.ndarray:
    if up == UpAxis.Y:
        return np.eye(3)
    if up == UpAxis.Z:
        return UP_Z_ROTATION.copy()
    raise ValueError(f"up must be 'y' or 'z', got {up!r}")
