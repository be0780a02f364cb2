"""A .glb read back with pygltflib and numpy alone (no shvis code): attributes and extras."""

from pathlib import Path

import numpy as np
import pygltflib

COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
DTYPES = {pygltflib.FLOAT: "<f4", pygltflib.UNSIGNED_INT: "<u4", pygltflib.UNSIGNED_SHORT: "<u2"}


def accessor_array(gltf: pygltflib.GLTF2, index: int) -> np.ndarray:
    accessor = gltf.accessors[index]
    view = gltf.bufferViews[accessor.bufferView]
    assert view.byteStride in (None, 0), "the writer packs every view tightly"
    width = COMPONENTS[accessor.type]
    data = np.frombuffer(
        gltf.binary_blob(),
        dtype=DTYPES[accessor.componentType],
        count=accessor.count * width,
        offset=view.byteOffset + (accessor.byteOffset or 0),
    )
    return data.reshape(accessor.count, width) if width > 1 else data


def read_glb(path: Path) -> tuple[pygltflib.GLTF2, dict[str, np.ndarray], np.ndarray, dict]:
    """(document, attributes by name, triangles (T, 3), the mesh's shvis extras)."""
    gltf = pygltflib.GLTF2.load_binary(str(path))
    (mesh,) = gltf.meshes
    (primitive,) = mesh.primitives
    attributes = {
        name: accessor_array(gltf, index)
        for name, index in vars(primitive.attributes).items()
        if index is not None
    }
    triangles = accessor_array(gltf, primitive.indices).reshape(-1, 3)
    return gltf, attributes, triangles, mesh.extras["shvis"]
