"""What determines a bake: :class:`BakeSettings`, the mode and scheme tuples, the limits.

The tuples here are the one list of each kind: the CLI's ``choices``, the GUI's combo
boxes and the help texts are built from them.

Bake modes (see :mod:`shvis.bake.transfer` for the estimators):

``"unshadowed"``      closed-form clamped-cosine transfer, no rays (AO = 1).
``"unshadowed+ao"``   the same transfer, plus ray-traced AO and bent normals (thesis 2.3.2:
                      unshadowed SH modulated by AO at display time, ``AO^1``).
``"shadowed"``        visibility inside T (and AO, bent normals) from one ray pass.
``"interreflected"``  the shadowed pass plus diffuse bounces (Sloan et al. 2002).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import pyvista as pv

from shvis.sh import n_coeffs
from shvis.sh.conventions import check_lmax, lmax_of

MODES: tuple[str, ...] = ("unshadowed", "unshadowed+ao", "shadowed", "interreflected")
TRACED_MODES: tuple[str, ...] = ("unshadowed+ao", "shadowed", "interreflected")
SCHEMES: tuple[str, ...] = ("stratified", "fibonacci")

#: Largest transfer a bake may write: ``vertices x (lmax+1)^2`` float32 values.
MAX_TRANSFER_BYTES = 2 << 30

#: Largest per-vertex SH work of a traced bake: ``rays x (lmax+1)^2`` multiply-adds (the
#: visibility times the pattern's basis table, whose size this is too). lmax 10 at 1024
#: rays is 124k; lmax 40 at 4096 rays (6.9M: minutes for the demo mesh) is refused.
MAX_RAY_COEFFS = 1 << 22


@dataclass(frozen=True)
class BakeSettings:
    """Everything that determines a bake's result (stored in the output's field data).

    ``rays`` is the exact number of rays per vertex; ``scheme`` the pattern turned about
    each normal -- spherical Fibonacci by default: lower error than stratified at every ray
    count for the same cost (``shvis bench bake``, ``bake_speed_accuracy.png``);
    ``offset`` is in units of the bounding-box diagonal.
    """

    lmax: int = 4
    mode: str = "shadowed"
    rays: int = 256
    seed: int = 0
    scheme: str = "fibonacci"
    offset: float = 1e-4
    bounces: int = 1
    albedo: float = 0.8

    @property
    def traced(self) -> bool:
        """Whether the bake casts rays."""
        return self.mode in TRACED_MODES

    def validate(self, n_vertices: int | None = None) -> BakeSettings:
        """Return self, or raise ``ValueError`` saying which setting is wrong.

        With ``n_vertices`` the size limits are checked too (see :func:`check_bake_size`).
        """
        check_lmax(self.lmax)
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)}, got {self.mode!r}")
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {', '.join(SCHEMES)}, got {self.scheme!r}")
        if self.traced and not 1 <= self.rays <= 1 << 20:
            raise ValueError(f"rays must be in [1, 1048576], got {self.rays}")
        if not 0 < self.offset < 0.1:
            raise ValueError(
                f"offset must be in (0, 0.1) of the bounding-box diagonal, got {self.offset}"
            )
        if self.mode == "interreflected" and not (1 <= self.bounces <= 8 and 0 <= self.albedo < 1):
            raise ValueError(
                f"interreflection needs 1..8 bounces and albedo in [0, 1), got "
                f"{self.bounces} and {self.albedo}"
            )
        if n_vertices is not None:
            check_bake_size(self, n_vertices)
        return self


def check_bake_size(settings: BakeSettings, n_vertices: int) -> None:
    """Refuse bakes whose output or per-vertex work exceeds what this tool is sized for.

    The message carries the estimate: coefficients per vertex, bytes written, and the
    per-vertex basis work of a traced bake.
    """
    n = n_coeffs(settings.lmax)
    size = n_vertices * n * 4
    if size > MAX_TRANSFER_BYTES:
        raise ValueError(
            f"lmax {settings.lmax} needs {n} coefficients per vertex = {size / 1e6:.0f} MB "
            f"for {n_vertices} vertices; the limit here is {MAX_TRANSFER_BYTES / 1e6:.0f} MB "
            f"(lmax <= {max_lmax_for_bytes(n_vertices)} for this mesh)"
        )
    if settings.mode in ("shadowed", "interreflected") and settings.rays * n > MAX_RAY_COEFFS:
        limit = int(np.sqrt(MAX_RAY_COEFFS / settings.rays)) - 1
        raise ValueError(
            f"lmax {settings.lmax} with {settings.rays} rays needs {settings.rays * n} SH "
            f"multiply-adds per vertex; the limit here is {MAX_RAY_COEFFS} (lmax <= {limit} at "
            f"{settings.rays} rays): more bands need more rays, and both cost time linearly"
        )


def max_lmax_for_bytes(n_vertices: int) -> int:
    """The largest lmax whose float32 transfer of ``n_vertices`` fits the byte limit."""
    per_vertex = MAX_TRANSFER_BYTES / (4 * max(1, n_vertices))
    return max(0, int(np.sqrt(per_vertex)) - 1)


def settings_of(mesh: pv.PolyData) -> BakeSettings | None:
    """The :class:`BakeSettings` stored in a baked mesh, or None if it has none."""
    fd = mesh.field_data
    values = {}
    for f in fields(BakeSettings):
        key = f"bake_{f.name}"
        if key not in fd:
            if f.name == "scheme":  # bakes written before the scheme was stored
                values[f.name] = "stratified"
                continue
            return None
        try:
            values[f.name] = type(getattr(BakeSettings(), f.name))(fd[key][0])
        except (IndexError, ValueError):
            return None
    return BakeSettings(**values)


def bake_mode_of(mesh: pv.PolyData) -> str:
    """The bake mode stored in a baked mesh (``"shadowed"`` when it says none)."""
    fd = mesh.field_data
    return str(fd["bake_mode"][0]) if "bake_mode" in fd else "shadowed"


def transfer_of(mesh: pv.PolyData) -> np.ndarray:
    """The mesh's ``sh_transfer`` as an (N, n) array, n = 1 included.

    pyvista stores a one-column point array as 1-D; everything downstream reads the
    coefficient count from ``shape[1]``.
    """
    if "sh_transfer" not in mesh.point_data:
        raise ValueError(
            "mesh has no 'sh_transfer': bake it first (`shvis bake MESH` or shvis.bake.bake)"
        )
    t = np.asarray(mesh.point_data["sh_transfer"])
    t = t.reshape(len(t), -1)
    lmax_of(t.shape[1])  # a square count, or a clear error
    return t


def part_ids_of(mesh: pv.PolyData) -> np.ndarray:
    """Each point's ``part_id`` (N,) int; all 0 for a mesh without parts."""
    if "part_id" not in mesh.point_data:
        return np.zeros(mesh.n_points, dtype=int)
    return np.asarray(mesh.point_data["part_id"]).astype(int)


def transfer_lmax(mesh: pv.PolyData) -> int:
    """Band limit of a baked mesh's transfer."""
    return lmax_of(transfer_of(mesh).shape[1])
