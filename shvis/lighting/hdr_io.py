"""Reading and writing HDR images: OpenEXR (OpenEXR 3.x bindings) and Radiance ``.hdr``.

Every reader returns linear radiance as (H, W, 3) float32 with rows top-down. Errors name
the file and the problem. NaN, Inf and negative pixels are counted, clamped and reported
with a :class:`BadPixelWarning` -- never passed on silently.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import OpenEXR

from shvis.io_utils import atomic_path
from shvis.native_output import captured_native_output

HDR_SUFFIXES = (".exr", ".hdr", ".pic")
EXR_MAGIC = bytes([0x76, 0x2F, 0x31, 0x01])


class BadPixelWarning(UserWarning):
    """An image contained NaN, Inf or negative pixels, which were clamped."""


@dataclass(frozen=True)
class BadPixels:
    """Counts of pixel values clamped on load (per colour value, not per pixel)."""

    nan: int = 0
    inf: int = 0
    negative: int = 0

    @property
    def total(self) -> int:
        """All clamped values."""
        return self.nan + self.inf + self.negative


def clean_pixels(rgb: np.ndarray, source: str) -> tuple[np.ndarray, BadPixels]:
    """Clamp NaN to 0, +Inf to the largest finite value, -Inf and negatives to 0.

    Warns with :class:`BadPixelWarning` naming ``source`` and the counts when anything
    was clamped. Returns the cleaned float32 copy and the counts.
    """
    data = np.array(rgb, dtype=np.float32)
    nan = np.isnan(data)
    posinf = np.isposinf(data)
    neg = (data < 0) & ~nan  # includes -Inf
    counts = BadPixels(
        int(nan.sum()),
        int(posinf.sum() + np.isneginf(data).sum()),
        int((neg & ~np.isneginf(data)).sum()),
    )
    if counts.total:
        finite = data[np.isfinite(data)]
        ceiling = float(finite.max()) if finite.size else 0.0
        data[nan | neg] = 0.0
        data[posinf] = max(ceiling, 0.0)
        warnings.warn(
            f"{source}: clamped {counts.nan} NaN, {counts.inf} Inf and {counts.negative} "
            "negative pixel values (lossy EXR compression near suns does this)",
            BadPixelWarning,
            stacklevel=3,
        )
    return data, counts


def read_exr(path: Path | str, part: int | str | None = None) -> np.ndarray:
    """RGB radiance of an OpenEXR file: (H, W, 3) float32, rows top-down.

    Scanline or tiled, half or float, ``RGB``/``RGBA``/``Y`` (grey, replicated) or layered
    ``<layer>.RGB`` channels. For multi-part files ``part`` picks a part by index or name;
    by default the first part with colour channels.
    """
    path = Path(path)
    _check_exists(path)
    with path.open("rb") as handle:
        magic = handle.read(4)
    if not magic:
        raise ValueError(f"{path}: empty file")
    if magic != EXR_MAGIC:
        raise ValueError(f"{path}: not an OpenEXR file (no EXR magic number)")
    parts, chosen, rgb, failure = [], None, None, None
    with captured_native_output() as printed:
        try:
            exr = OpenEXR.File(str(path), separate_channels=False)
            parts = list(exr.parts)
            chosen = _choose_part(path, parts, part) if parts else None
            rgb = _colour_channels(chosen.channels) if chosen is not None else None
        except ValueError:
            raise
        except Exception as exc:  # the bindings raise RuntimeError/OSError variants
            failure = str(exc)
    complaints = [line for line in printed if "EXR_ERR" in line or "xception" in line]
    if failure is not None or complaints or not parts:
        reason = _exr_reason(complaints) or failure or "no readable parts"
        raise ValueError(f"{path}: truncated or corrupt OpenEXR file: {reason}")
    if rgb is None:
        raise ValueError(f"{path}: part {chosen.name()!r} has no RGB, RGBA or Y channels")
    if rgb.shape[0] == 0 or rgb.shape[1] == 0:
        raise ValueError(f"{path}: image has zero size")
    return rgb.astype(np.float32)


def _choose_part(path: Path, parts: list, part: int | str | None):
    """The part asked for, or the first with colour channels."""
    if part is None:
        candidates = [p for p in parts if _colour_channels(p.channels) is not None]
        if not candidates:
            names = sorted({n for p in parts for n in p.channels})
            raise ValueError(f"{path}: no RGB, RGBA or Y channels (found: {', '.join(names)})")
        return candidates[0]
    matches = [p for i, p in enumerate(parts) if part in (i, p.name())]
    if not matches:
        raise ValueError(f"{path}: no part {part!r}; parts are {[p.name() for p in parts]}")
    return matches[0]


def _exr_reason(printed: list[str]) -> str | None:
    """OpenEXR's most specific printed line, without the file name and error code."""
    coded = [line for line in printed if "EXR_ERR" in line]
    if not coded:
        return printed[-1] if printed else None
    return re.sub(r"^.*?\(EXR_ERR_\w+\)\s*", "", coded[-1])


def _colour_channels(channels: dict) -> np.ndarray | None:
    """(H, W, 3) from a part's channel dict, or None when it has no colour."""
    for key in list(channels):
        name = key.split(".")[-1]
        if name in ("RGB", "RGBA"):
            return np.asarray(channels[key].pixels)[..., :3]
    if all(c in channels for c in "RGB"):
        return np.stack([np.asarray(channels[c].pixels) for c in "RGB"], axis=-1)
    for key in channels:
        if key.split(".")[-1] == "Y":
            y = np.asarray(channels[key].pixels)
            return np.repeat(y[..., None], 3, axis=-1)
    return None


def write_exr(path: Path | str, rgb: np.ndarray, half: bool = False) -> Path:
    """Write (H, W, 3) linear RGB as a ZIP-compressed scanline EXR, atomically."""
    path = Path(path)
    data = np.ascontiguousarray(rgb, dtype=np.float16 if half else np.float32)
    if data.ndim != 3 or data.shape[2] != 3 or 0 in data.shape:
        raise ValueError(f"{path}: need an (H, W, 3) image to write, got {data.shape}")
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with atomic_path(path) as tmp:
        OpenEXR.File(header, {"RGB": data}).write(str(tmp))
    return path


def read_hdr(path: Path | str) -> np.ndarray:
    """RGB radiance of a Radiance ``.hdr`` (RGBE) file through VTK's ``vtkHDRReader``."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOImage import vtkHDRReader

    from shvis.vtk_messages import captured_vtk_messages, useful_lines

    path = Path(path)
    _check_exists(path)
    if path.stat().st_size == 0:
        raise ValueError(f"{path}: empty file")
    reader = vtkHDRReader()
    if not reader.CanReadFile(str(path)):
        raise ValueError(f"{path}: not a Radiance HDR (RGBE) file (no '#?' header)")
    reader.SetFileName(str(path))
    with captured_vtk_messages() as messages:
        reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    scalars = image.GetPointData().GetScalars()
    if messages or scalars is None or w * h == 0:
        reason = (useful_lines(messages) or ["no pixels"])[0]
        raise ValueError(f"{path}: truncated or corrupt Radiance HDR file: {reason}")
    data = vtk_to_numpy(scalars).reshape(h, w, -1)[..., :3]
    return np.ascontiguousarray(data[::-1], dtype=np.float32)  # VTK rows run bottom-up


def read_image(path: Path | str, part: int | str | None = None) -> np.ndarray:
    """Any supported HDR file by its extension: (H, W, 3) float32, not yet cleaned."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".exr":
        return read_exr(path, part=part)
    if suffix in (".hdr", ".pic"):
        return read_hdr(path)
    raise ValueError(
        f"{path}: unknown HDR image type {suffix!r}; expected one of {', '.join(HDR_SUFFIXES)}"
    )


def _check_exists(path: Path) -> None:
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    if path.is_dir():
        raise ValueError(f"{path}: is a directory, not an image")
