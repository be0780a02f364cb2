"""Baked meshes on disk: ``.vtp`` files (ParaView reads them) written atomically.

The bake settings and the SHA-256 of the source mesh travel in the field data
(``bake_*``); :func:`bake_cached` reuses a file only when both match.
"""

from __future__ import annotations

import os
from dataclasses import asdict
from pathlib import Path

import pyvista as pv

from shvis.bake.baked import _SOURCE_HASH, _TRANSFER, is_baked, mesh_hash, settings_of
from shvis.bake.settings import BakeSettings
from shvis.bake.transfer import bake
from shvis.io_utils import atomic_path
from shvis.mesh.vtk_readers import read_mesh_file


def cache_dir() -> Path:
    """Where automatic bakes go: ``$XDG_CACHE_HOME/shvis/bakes`` (never beside the input)."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "shvis" / "bakes"


def cache_path(name: str, key: str, settings: BakeSettings) -> Path:
    """The cache file of a bake of mesh ``name`` (``key``: a hash naming its source)."""
    s = settings
    return cache_dir() / (
        f"{name}-{key[:16]}-l{s.lmax}-{s.mode.replace('+', '_')}-{s.scheme}-{s.rays}-s{s.seed}"
        f"-{s.estimator}.vtp"
    )


def save_baked(mesh: pv.PolyData, path: Path | str) -> Path:
    """Write a baked mesh as ``.vtp`` via a temporary file and a rename."""
    path = Path(path)
    if path.suffix.lower() != ".vtp":
        raise ValueError(f"{path}: baked meshes are written as .vtp")
    if not is_baked(mesh):
        raise ValueError(f"{path}: the mesh carries no '{_TRANSFER}' to save")
    with atomic_path(path) as tmp:
        mesh.save(str(tmp), binary=True)
    return path


def load_baked(path: Path | str) -> pv.PolyData:
    """Read a baked ``.vtp``; ``ValueError`` naming the file when it is not one."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    mesh = read_mesh_file(path)  # ValueError naming the file and VTK's reason
    if not is_baked(mesh) or settings_of(mesh) is None:
        raise ValueError(
            f"{path}: not a shvis bake (no sh_transfer / bake settings); bake it "
            "with `shvis bake MESH -o OUT.vtp`"
        )
    return mesh


def bake_cached(mesh: pv.PolyData, path: Path | str, **settings) -> tuple[pv.PolyData, bool]:
    """Load ``path`` if it holds this mesh baked with these settings, else bake and save.

    Returns ``(baked, reused)``. Keyword arguments are those of :func:`shvis.bake.bake`.
    """
    path = Path(path)
    wanted = BakeSettings(
        **{k: v for k, v in settings.items() if k in BakeSettings.__dataclass_fields__}
    ).validate()
    if path.exists():
        try:
            cached = load_baked(path)
        except ValueError:
            cached = None
        if (
            cached is not None
            and settings_of(cached) == wanted
            and str(cached.field_data[_SOURCE_HASH][0]) == mesh_hash(mesh)
        ):
            return cached, True
    baked = bake(
        mesh,
        **{
            **asdict(wanted),
            **{k: v for k, v in settings.items() if k not in BakeSettings.__dataclass_fields__},
        },
    )
    save_baked(baked, path)
    return baked, False
