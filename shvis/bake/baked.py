"""A baked mesh: :class:`BakedMesh`, the one owner of the point-data layout of a bake.

A bake travels as a ``pyvista.PolyData`` (what VTK renders and ``.vtp`` files hold) with

* point data ``sh_transfer`` (N, (lmax+1)^2) float32 -- the diffuse transfer ``T_i``
  (``docs/conventions.md``); one column (lmax 0) is stored 1-D by pyvista;
* point data ``ao`` (N,) float32 -- cosine-weighted ambient occlusion, 1 = unoccluded;
* point data ``bent_normal`` (N, 3) float32 -- unit, world frame (0 at dead vertices);
* field data ``bake_<field>`` for every :class:`~shvis.bake.settings.BakeSettings` field,
  and ``bake_source_hash`` (:func:`mesh_hash` of the mesh it was baked from);
* the source mesh's own arrays: point ``Normals`` (N, 3) and ``part_id`` (N,) int.

Nothing outside this module and :mod:`shvis.bake.cache` spells those keys
(``tests/bake/test_baked.py`` greps for them); everything else reads a bake through a
:class:`BakedMesh`. Files written before this type existed load unchanged: the layout is
the same.
"""

from __future__ import annotations

import hashlib
from dataclasses import asdict, dataclass, fields

import numpy as np
import pyvista as pv

from shvis.bake.settings import BakeMode, BakeSettings, Estimator, Scheme
from shvis.sh.conventions import lmax_of

_TRANSFER = "sh_transfer"
_AO = "ao"
_BENT = "bent_normal"
_PART = "part_id"
_PREFIX = "bake_"
_SOURCE_HASH = "bake_source_hash"
#: What a bake written before a setting was stored used: the stratified pattern, the
#: plain estimator.
_BEFORE_STORED = {"scheme": Scheme.STRATIFIED.value, "estimator": Estimator.PLAIN.value}


def mesh_hash(mesh: pv.PolyData) -> str:
    """SHA-256 of the points, faces and normals: what a cached bake depends on."""
    h = hashlib.sha256()
    for part, dtype in (
        (mesh.points, np.float64),
        (mesh.regular_faces, np.int64),
        (mesh.point_data["Normals"], np.float64),
    ):
        h.update(memoryview(np.ascontiguousarray(part, dtype=dtype)).cast("B"))  # no copy
    return h.hexdigest()


def is_baked(mesh: pv.DataSet) -> bool:
    """Whether ``mesh`` carries a transfer (a bake's point data)."""
    return _TRANSFER in mesh.point_data


@dataclass(frozen=True, eq=False)
class BakedMesh:
    """A view of a baked ``PolyData``: typed accessors for its transfer, AO, settings.

    Holds the polydata itself (no copy); :meth:`to_polydata` hands it back. Build one with
    :meth:`from_polydata` (checks that a transfer is there) or :meth:`create` (writes the
    layout onto a copy of a source mesh).
    """

    polydata: pv.PolyData

    @classmethod
    def from_polydata(cls, mesh: pv.PolyData) -> BakedMesh:
        """Wrap a baked mesh; ``ValueError`` when it carries no transfer (or a bad one)."""
        if isinstance(mesh, BakedMesh):
            return mesh
        if not is_baked(mesh):
            raise ValueError(
                f"mesh has no '{_TRANSFER}': bake it first (`shvis bake MESH` or shvis.bake.bake)"
            )
        baked = cls(mesh)
        baked.transfer  # a square coefficient count, or a clear error  # noqa: B018
        return baked

    @classmethod
    def create(
        cls,
        mesh: pv.PolyData,
        transfer: np.ndarray,
        ao: np.ndarray,
        bent_normal: np.ndarray,
        settings: BakeSettings | dict,
        *,
        source_hash: str | None = None,
        deep: bool = True,
    ) -> BakedMesh:
        """A copy of ``mesh`` (shallow with ``deep=False``) carrying the bake's arrays.

        ``transfer`` (N, n), ``ao`` (N,), ``bent_normal`` (N, 3) are stored as float32
        (float32 arrays, memory-mapped ones too, go to VTK without a copy); ``settings``
        a :class:`BakeSettings` or the dict of its stored fields (keyframe poses).
        """
        out = mesh.copy(deep=deep)
        out.point_data[_TRANSFER] = np.asarray(transfer, np.float32)
        out.point_data[_AO] = np.asarray(ao, np.float32)
        out.point_data[_BENT] = np.asarray(bent_normal, np.float32)
        stored = asdict(settings) if isinstance(settings, BakeSettings) else dict(settings)
        for key, value in stored.items():
            out.field_data[f"{_PREFIX}{key}"] = [value]
        if source_hash is not None:
            out.field_data[_SOURCE_HASH] = [source_hash]
        return cls.from_polydata(out)

    def to_polydata(self) -> pv.PolyData:
        """The polydata this view reads (shared, not copied)."""
        return self.polydata

    @property
    def n_points(self) -> int:
        """Number of vertices N."""
        return self.polydata.n_points

    @property
    def transfer(self) -> np.ndarray:
        """Transfer (N, n) as stored (float32), n = 1 included (pyvista stores it 1-D)."""
        t = np.asarray(self.polydata.point_data[_TRANSFER])
        t = t.reshape(len(t), -1)
        lmax_of(t.shape[1])
        return t

    @property
    def lmax(self) -> int:
        """Band limit of the stored transfer."""
        return lmax_of(self.transfer.shape[1])

    @property
    def ao(self) -> np.ndarray:
        """Ambient occlusion (N,) float32, 1 = unoccluded."""
        return np.asarray(self.polydata.point_data[_AO])

    @property
    def bent_normal(self) -> np.ndarray:
        """Bent normals (N, 3) float32, unit (0 at dead vertices)."""
        return np.asarray(self.polydata.point_data[_BENT])

    @property
    def normals(self) -> np.ndarray:
        """Vertex normals (N, 3) of the source mesh."""
        return np.asarray(self.polydata.point_data["Normals"])

    @property
    def part_ids(self) -> np.ndarray:
        """Each point's part (N,) int; all 0 for a mesh without parts."""
        if _PART not in self.polydata.point_data:
            return np.zeros(self.n_points, dtype=int)
        return np.asarray(self.polydata.point_data[_PART]).astype(int)

    @property
    def settings(self) -> BakeSettings | None:
        """The :class:`BakeSettings` stored in the field data, or None if incomplete."""
        return settings_of(self.polydata)

    @property
    def stored_settings(self) -> dict:
        """Every ``bake_<field>`` value stored in the field data (source hash excluded)."""
        fd = self.polydata.field_data
        return {
            key.removeprefix(_PREFIX): fd[key][0]
            for key in fd
            if key.startswith(_PREFIX) and key != _SOURCE_HASH
        }

    @property
    def mode(self) -> str:
        """The bake mode stored (``"shadowed"`` when the file says none)."""
        fd = self.polydata.field_data
        key = f"{_PREFIX}mode"
        return str(fd[key][0]) if key in fd else BakeMode.SHADOWED.value

    @property
    def source_hash(self) -> str | None:
        """:func:`mesh_hash` of the mesh it was baked from, or None."""
        fd = self.polydata.field_data
        return str(fd[_SOURCE_HASH][0]) if _SOURCE_HASH in fd else None

    def array_bytes(self) -> int:
        """Bytes of the bake's own arrays (transfer, AO, bent normals)."""
        pd = self.polydata.point_data
        return sum(pd[k].nbytes for k in (_TRANSFER, _AO, _BENT))


def settings_of(mesh: pv.PolyData) -> BakeSettings | None:
    """The :class:`BakeSettings` stored in a baked mesh, or None if it has none."""
    fd = mesh.field_data
    values = {}
    for f in fields(BakeSettings):
        key = f"{_PREFIX}{f.name}"
        if key not in fd:
            if f.name in _BEFORE_STORED:  # bakes written before the field was stored
                values[f.name] = _BEFORE_STORED[f.name]
                continue
            return None
        try:
            values[f.name] = type(getattr(BakeSettings(), f.name))(fd[key][0])
        except (IndexError, ValueError):
            return None
    return BakeSettings(**values)


def transfer_of(mesh: pv.PolyData) -> np.ndarray:
    """The mesh's transfer as an (N, n) array (the README's name for it)."""
    return BakedMesh.from_polydata(mesh).transfer
