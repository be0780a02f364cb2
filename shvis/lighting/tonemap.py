"""Tonemapping of linear HDR radiance to display values in [0, 1].

The pipeline, in this order (the GLSL in ``shaders/tonemap.glsl`` implements the same
formulas for the GPU path and the skybox):

1. exposure: ``x * 2^stops``;
2. operator: ``"linear"`` (clamp), ``"reinhard"`` ``x / (1 + x)``, ``"filmic"`` (Narkowicz'
   2015 fit of the ACES curve, ``x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14)``), or a
   camera response curve (:class:`CameraResponse`, which replaces both 2. and 3.);
3. encoding: ``"srgb"`` (IEC 61966-2-1 piecewise curve) or a power ``x^(1/gamma)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

import numpy as np


class ToneOperator(StrEnum):
    """Tone curves (string values: the CLI's, JSON's and saved sessions' spelling)."""

    LINEAR = "linear"
    REINHARD = "reinhard"
    FILMIC = "filmic"


OPERATORS: tuple[str, ...] = tuple(op.value for op in ToneOperator)

#: The display encoding that is not a power law.
SRGB = "srgb"

#: Response curves go to the GPU as a LUT of this many entries over ``log2 x`` in this
#: range (exposed radiance; below it the curve's darkest value, above its brightest).
RESPONSE_LUT_SIZE = 1024
RESPONSE_LOG2_RANGE = (-12.0, 8.0)


def expose(rgb: np.ndarray, stops: float = 0.0) -> np.ndarray:
    """Scale linear radiance by ``2^stops``."""
    return np.asarray(rgb, dtype=np.float64) * 2.0**stops


def apply_operator(x: np.ndarray, operator: str = "reinhard") -> np.ndarray:
    """Map exposed radiance (>= 0) to [0, 1] with a tone curve."""
    x = np.maximum(np.asarray(x, dtype=np.float64), 0.0)
    if operator == "linear":
        return np.clip(x, 0.0, 1.0)
    if operator == "reinhard":
        return x / (1.0 + x)
    if operator == "filmic":
        return np.clip(x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0)
    raise ValueError(f"unknown tonemap operator {operator!r}; choose one of {', '.join(OPERATORS)}")


def srgb_encode(x: np.ndarray) -> np.ndarray:
    """Apply the sRGB transfer: ``12.92 x`` below 0.0031308, else ``1.055 x^(1/2.4) - 0.055``."""
    x = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def gamma_encode(x: np.ndarray, gamma: float = 2.2) -> np.ndarray:
    """Power-law encoding ``x^(1/gamma)``."""
    if isinstance(gamma, str) or gamma is None or not gamma > 0:
        raise ValueError(f"gamma must be > 0, got {gamma}")
    return np.power(np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0), 1.0 / gamma)


def tonemap(
    rgb: np.ndarray,
    exposure: float = 0.0,
    operator: str = "reinhard",
    gamma: float | str = SRGB,
    response: CameraResponse | None = None,
) -> np.ndarray:
    """Display values in [0, 1] of linear radiance (any shape, channels last).

    ``gamma="srgb"`` encodes with the sRGB curve; a number uses a pure power law. A
    ``response`` curve, when given, replaces the operator and the encoding.
    """
    x = expose(rgb, exposure)
    if response is not None:
        return response.apply(x)
    y = apply_operator(x, operator)
    return srgb_encode(y) if gamma == SRGB else gamma_encode(y, gamma)


def to_uint8(display: np.ndarray) -> np.ndarray:
    """Quantise [0, 1] display values to 8 bits (round half up)."""
    return np.floor(np.clip(display, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)


@dataclass(frozen=True, eq=False)
class CameraResponse:
    """A camera response curve: ``log_exposure[z, c]`` is ``g(z) = ln(E dt)`` per channel.

    ``g`` is Debevec & Malik's (1997) response for pixel values ``z = 0 .. K-1`` (K = 256 in
    HDR Shop's curves); :meth:`apply` inverts it as a 1-D LUT: radiance ``x`` maps to the
    pixel value ``z`` with ``g(z) = ln x``, divided by ``K - 1``. Two curves are equal only
    when they are the same object; ``name`` says where one came from.
    """

    log_exposure: np.ndarray
    name: str = ""

    def __post_init__(self) -> None:
        g = self.log_exposure
        if g.ndim != 2 or g.shape[1] != 3 or g.shape[0] < 2:
            raise ValueError(f"a response curve needs (K, 3) values, got {g.shape}")
        if np.any(np.diff(g, axis=0) < 0) or not np.all(np.isfinite(g)):
            raise ValueError("a response curve must be finite and non-decreasing in z")

    def apply(self, x: np.ndarray) -> np.ndarray:
        """Display values in [0, 1] of exposed radiance (..., 3)."""
        x = np.asarray(x, dtype=np.float64)
        logx = np.log(np.maximum(x, 1e-30))
        k = self.log_exposure.shape[0]
        z = np.arange(k, dtype=np.float64)
        out = np.empty_like(x)
        for c in range(3):
            out[..., c] = np.interp(logx[..., c], self.log_exposure[:, c], z) / (k - 1)
        return out

    def lut(
        self, size: int = RESPONSE_LUT_SIZE, log2_range: tuple[float, float] = RESPONSE_LOG2_RANGE
    ) -> np.ndarray:
        """The curve sampled as a (size, 3) LUT for GLSL.

        Entry ``i`` is at ``log2 x = lo + i (hi - lo) / (size - 1)``; the shader
        interpolates linearly between entries.
        """
        x = 2.0 ** np.linspace(*log2_range, size)
        return self.apply(np.repeat(x[:, None], 3, axis=1))

    @classmethod
    def load(cls, path: Path | str) -> CameraResponse:
        """Read an HDR Shop-style curve file (``.m``): K rows of 1 or 3 numbers.

        Lines starting with ``%`` or ``#`` are comments; MATLAB brackets, commas and
        semicolons are ignored. One column is used for all three channels.
        """
        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"{path}: no such file")
        rows = []
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            text = line.split("%")[0].split("#")[0]
            for ch in "[];,=":
                text = text.replace(ch, " ")
            fields = [f for f in text.split() if f]
            if not fields or not _is_number(fields[0]):
                continue
            try:
                rows.append([float(f) for f in fields])
            except ValueError as exc:
                raise ValueError(f"{path}:{number}: not a number in {line.strip()!r}") from exc
        widths = {len(r) for r in rows}
        if not rows or widths - {1, 3}:
            raise ValueError(
                f"{path}: expected rows of 1 or 3 numbers, got widths {sorted(widths)}"
            )
        if len(widths) > 1:
            raise ValueError(f"{path}: rows mix 1 and 3 columns")
        g = np.array(rows)
        if g.shape[1] == 1:
            g = np.repeat(g, 3, axis=1)
        try:
            return cls(g, name=path.name)
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from exc


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


#: Display colours (sRGB, 0..1) of the diverging map for signed values at -1, 0 and +1:
#: blue, light grey, red (Moreland's cool-warm end points and midpoint).
DIVERGING_STOPS = np.array([[0.230, 0.299, 0.754], [0.865, 0.865, 0.865], [0.706, 0.016, 0.150]])
#: Rec. 709 luminance weights of linear RGB.
REC709 = np.array([0.2126, 0.7152, 0.0722])


def diverging(rgb: np.ndarray, stops: float = 0.0) -> np.ndarray:
    """Signed linear values (N, 3) to display colours (N, 3) in [0, 1].

    ``v = luminance(rgb) 2^stops``, clamped to [-1, 1], interpolated linearly between
    :data:`DIVERGING_STOPS` -- so at exposure ``stops`` the map's ends stand for
    ``+-2^-stops`` in radiance units (the legend's range). Same formula as
    ``shvisDiverging`` in ``shaders/tonemap.glsl``.
    """
    v = np.clip(np.asarray(rgb, np.float64) @ REC709 * 2.0**stops, -1.0, 1.0)
    low, mid, high = DIVERGING_STOPS
    t = np.abs(v)[:, None]
    return np.where(v[:, None] < 0, mid + (low - mid) * t, mid + (high - mid) * t)
