"""Where a bake's results go as chunks finish: arrays in memory, or memory-mapped files.

A bake of V vertices at lmax L fills ``transfer`` (V, (L+1)^2), ``ao`` (V,) and
``bent`` (V, 3), all float32 as stored in the ``.vtp``. :class:`BakeArrays` preallocates
them once and every finished chunk (a local thread's, a Dask task's) is written into its
rows -- no list of parts, no concatenated copy. With ``scratch`` the three arrays are
``.npy`` files in that directory opened with :func:`numpy.lib.format.open_memmap`: the
results live in the page cache, which the kernel writes back and evicts as it needs, so a
10M-vertex bake (1 GB of lmax-4 transfer) holds no result memory of its own.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


def result_array(name: str, shape: tuple[int, ...], scratch: Path | str | None) -> np.ndarray:
    """A zeroed float32 array, or the new file ``scratch/name.npy`` memory-mapped."""
    if scratch is None:
        return np.zeros(shape, np.float32)
    Path(scratch).mkdir(parents=True, exist_ok=True)
    path = Path(scratch) / f"{name}.npy"
    return np.lib.format.open_memmap(path, mode="w+", dtype=np.float32, shape=shape)


@dataclass
class BakeArrays:
    """The preallocated results of one bake (``transfer`` None for ``unshadowed+ao``)."""

    transfer: np.ndarray | None
    ao: np.ndarray
    bent: np.ndarray

    @classmethod
    def allocate(
        cls, n_vertices: int, n_coeffs: int | None, scratch: Path | str | None = None
    ) -> BakeArrays:
        """Arrays for ``n_vertices``; memory-mapped ``.npy`` files in ``scratch`` if given."""
        transfer = (
            None if n_coeffs is None else result_array("transfer", (n_vertices, n_coeffs), scratch)
        )
        return cls(
            transfer,
            result_array("ao", (n_vertices,), scratch),
            result_array("bent", (n_vertices, 3), scratch),
        )

    def write(
        self,
        rows: np.ndarray | slice,
        transfer: np.ndarray | None,
        ao: np.ndarray,
        bent: np.ndarray,
    ) -> None:
        """Store one chunk's results at ``rows`` (positions in the bake's vertex order)."""
        if self.transfer is not None and transfer is not None:
            self.transfer[rows] = transfer
        self.ao[rows] = ao
        self.bent[rows] = bent
