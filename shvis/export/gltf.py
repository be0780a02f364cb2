"""A :class:`~shvis.export.baked_light.BakedLight` as one binary glTF 2.0 file (``.glb``).

One mesh, one node, one scene. The primitive's attributes, each its own tightly packed
buffer view of little-endian float32:

* ``POSITION``, ``NORMAL`` (VEC3), ``COLOR_0`` (VEC3, linear ``albedo x E``);
* ``_AO`` (SCALAR) and ``_SH_T0``, ``_SH_T1``, ... (VEC4): the transfer, four coefficients
  each (:data:`~shvis.export.baked_light.CONVENTIONS`);

indices as uint32 triangles; a material with ``KHR_materials_unlit`` and a white base
colour, so a plain glTF viewer shows the baked colours as they are. The mesh's ``extras``
hold ``{"shvis": ...}``: the light, the bake, units, conventions and the attribute names.
three.js' ``GLTFLoader`` hands the custom attributes over lower-cased (``_sh_t0``) and the
extras as ``mesh.userData.shvis``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pygltflib

from shvis import __version__
from shvis.export.baked_light import BakedLight
from shvis.io_utils import atomic_path

#: The custom attribute of the ``k``-th transfer vec4 (glTF: custom names start with "_").
TRANSFER_ATTRIBUTE = "_SH_T{}"
AO_ATTRIBUTE = "_AO"
UNLIT = "KHR_materials_unlit"
_TYPES = {1: pygltflib.SCALAR, 3: pygltflib.VEC3, 4: pygltflib.VEC4}


def transfer_attributes(count: int) -> list[str]:
    """Names of ``count`` transfer vec4 attributes: ``_SH_T0`` ... ``_SH_T{count-1}``."""
    return [TRANSFER_ATTRIBUTE.format(k) for k in range(count)]


def write_glb(light: BakedLight, path: Path | str) -> Path:
    """Write ``light`` as a ``.glb`` at ``path`` (atomically: a temporary file, a rename)."""
    path = Path(path)
    if path.suffix.lower() != ".glb":
        raise ValueError(f"{path}: the glTF is written as binary .glb")
    gltf = _document(light)
    with atomic_path(path) as tmp:
        gltf.save_binary(str(tmp))
    return path


def _document(light: BakedLight) -> pygltflib.GLTF2:
    """The glTF document with its binary blob set."""
    names = transfer_attributes(light.transfer_vectors)
    columns = {
        "POSITION": light.positions,
        "NORMAL": light.normals,
        "COLOR_0": light.colors,
        AO_ATTRIBUTE: light.ao[:, None],
        **{name: light.transfer[:, 4 * k : 4 * k + 4] for k, name in enumerate(names)},
    }
    blob = bytearray()
    views: list[pygltflib.BufferView] = []
    accessors: list[pygltflib.Accessor] = []
    attributes: dict[str, int] = {}
    for name, column in columns.items():
        data = np.ascontiguousarray(column, dtype="<f4")
        views.append(_view(blob, data, pygltflib.ARRAY_BUFFER))
        bounds = {}
        if name == "POSITION":  # required there
            bounds = {"min": data.min(axis=0).tolist(), "max": data.max(axis=0).tolist()}
        accessors.append(
            pygltflib.Accessor(
                bufferView=len(views) - 1,
                componentType=pygltflib.FLOAT,
                count=len(data),
                type=_TYPES[data.shape[1]],
                **bounds,
            )
        )
        attributes[name] = len(accessors) - 1
    indices = np.ascontiguousarray(light.triangles.ravel(), dtype="<u4")
    views.append(_view(blob, indices, pygltflib.ELEMENT_ARRAY_BUFFER))
    accessors.append(
        pygltflib.Accessor(
            bufferView=len(views) - 1,
            componentType=pygltflib.UNSIGNED_INT,
            count=len(indices),
            type=pygltflib.SCALAR,
        )
    )
    extras = {
        **light.extras,
        "attributes": {"transfer": names, "ao": AO_ATTRIBUTE, "color": "COLOR_0"},
    }
    primitive = pygltflib.Primitive(
        attributes=pygltflib.Attributes(**attributes),
        indices=len(accessors) - 1,
        material=0,
        mode=pygltflib.TRIANGLES,
    )
    gltf = pygltflib.GLTF2(
        asset=pygltflib.Asset(version="2.0", generator=f"shvis {__version__}"),
        scene=0,
        scenes=[pygltflib.Scene(nodes=[0])],
        nodes=[pygltflib.Node(mesh=0, name=light.name)],
        meshes=[pygltflib.Mesh(name=light.name, primitives=[primitive], extras={"shvis": extras})],
        materials=[
            pygltflib.Material(
                name="baked vertex colours",
                pbrMetallicRoughness=pygltflib.PbrMetallicRoughness(
                    baseColorFactor=[1.0, 1.0, 1.0, 1.0], metallicFactor=0.0
                ),
                extensions={UNLIT: {}},
            )
        ],
        extensionsUsed=[UNLIT],
        accessors=accessors,
        bufferViews=views,
        buffers=[pygltflib.Buffer(byteLength=len(blob))],
    )
    gltf.set_binary_blob(bytes(blob))
    return gltf


def _view(blob: bytearray, data: np.ndarray, target: int) -> pygltflib.BufferView:
    """Append ``data`` to ``blob`` (4-byte aligned) and return its buffer view."""
    offset = len(blob)
    blob.extend(data.tobytes())
    return pygltflib.BufferView(buffer=0, byteOffset=offset, byteLength=data.nbytes, target=target)
