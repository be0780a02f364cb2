"""What a picture shows: display modes and the one :class:`DisplayState` (no VTK, no Qt).

The GPU shader (``shaders/sh_vertex_impl.glsl``) and the CPU reference
(:func:`shvis.shading.shade.shade_display`) both compute, per vertex and linear RGB channel,
with ``L'`` the light in the object's frame, ``s`` the SH scale, ``rho`` the albedo:

============== =========================================================================
``sh``         ``s rho (T . L')`` -- the baked transfer alone, never times AO
``sh_ao``      ``s rho (T . L') AO^k`` -- k: ``ao_exponent``; ``"auto"`` is 1 for
               ``unshadowed+ao`` bakes (the thesis' SH x AO) and 0 otherwise (shadowed T
               holds the visibility already; multiplying again would count it twice)
``bent``       ``s rho (T_u(b) . L') AO^k`` -- the unshadowed transfer along the bent
               normal ``b``, ``T_u(b)_lm = (1/pi) sqrt(4 pi/(2l+1)) z_l Y_lm(b)``; ``"auto"``
               k is 1 (bent normals with AO, Landis 2002)
``ao``         ``AO`` as grey (no light, no tonemap operator: AO 1 shows as display 1)
``band:<l>``   ``s rho`` times band l of ``T . L'`` (no AO; signed: the diverging map)
``coeff:<i>``  ``s rho T_i L'_i`` (no AO)
``cpu_reference`` the ``sh_ao`` colours computed on the CPU (numpy + Python tonemap),
               drawn as vertex colours by plain VTK: the independent check of the GPU path
``error``      the ``sh_ao`` model's relative error per vertex against a ray-traced
               reference (:func:`shvis.accuracy.error.relative_error`), on a colour scale
``ringing``    the ``cpu_reference`` picture with every vertex whose irradiance is negative
               before clamping (SH ringing, :mod:`shvis.lighting.ringing`) marked in
               :data:`RINGING_COLOR`
============== =========================================================================

Lights taken out of the map (:class:`~shvis.lighting.DirectionalLight`, irradiance
``E_j``, per-vertex cosine visibility ``C_j`` over the light's own texels in the object
frame: :mod:`shvis.bake.light_visibility`) add their direct term
``s rho sum_j (E_j / pi) C_j`` to ``sh``, ``sh_ao``, ``bent``, ``cpu_reference``, ``error``
and ``ringing`` (never times AO: each light's shadow is in ``C_j``); the SH light is then
the residual's. Band, coefficient and AO views
show the SH part alone.

Colours then go through the tonemap (:mod:`shvis.lighting.tonemap`): exposure, operator,
sRGB or a power law -- or a camera response curve in place of operator and encoding.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from shvis.bake.settings import MODES as BAKE_MODES
from shvis.lighting.tonemap import OPERATORS, SRGB, CameraResponse


class DisplayKind(StrEnum):
    """The kinds of display mode (the module docstring's table); values as users type them."""

    SH_AO = "sh_ao"
    SH = "sh"
    BENT = "bent"
    AO = "ao"
    BAND = "band"
    COEFF = "coeff"
    CPU_REFERENCE = "cpu_reference"
    ERROR = "error"
    RINGING = "ringing"


class TransferKind(StrEnum):
    """What the vertex shader evaluates for a mode: the transfer, AO, or the bent normal's."""

    TRANSFER = "transfer"
    AO = "ao"
    BENT = "bent"


#: Kinds that take an argument: a band ``band:<l>`` or a flat coefficient ``coeff:<i>``.
_ARGUMENT = {DisplayKind.BAND: "<l>", DisplayKind.COEFF: "<i>"}
#: Display modes; ``<l>`` and ``<i>`` stand for a band and a flat coefficient index.
DISPLAY_MODES: tuple[str, ...] = tuple(
    f"{kind.value}:{_ARGUMENT[kind]}" if kind in _ARGUMENT else kind.value for kind in DisplayKind
)
#: Modes without an argument (the GUI lists these, then ``band:0 .. band:lmax``).
PLAIN_MODES: tuple[str, ...] = tuple(m for m in DISPLAY_MODES if "<" not in m)

AUTO = "auto"

#: Modes drawn from CPU colours by plain VTK (the GPU actor hidden).
CPU_KINDS = (DisplayKind.CPU_REFERENCE.value, DisplayKind.ERROR.value, DisplayKind.RINGING.value)
#: The ``ringing`` mode's mark (8-bit sRGB): a colour no tonemapped light takes.
RINGING_COLOR = (255, 0, 255)


@dataclass(frozen=True)
class ParsedMode:
    """A display mode split into its kind and argument."""

    kind: str
    arg: int | None = None

    @property
    def shader_kind(self) -> TransferKind:
        """What the shader evaluates: the transfer, AO or the bent normal's transfer."""
        if self.kind in (DisplayKind.AO, DisplayKind.BENT):
            return TransferKind(self.kind)
        return TransferKind.TRANSFER

    @property
    def signed(self) -> bool:
        """Whether the values shown are signed (a band or a coefficient alone)."""
        return self.kind in ("band", "coeff")

    @property
    def uses_ao(self) -> bool:
        """Whether ``AO^k`` multiplies the result."""
        return self.kind in ("sh_ao", "bent", "cpu_reference", "error", "ringing")

    @property
    def with_lights(self) -> bool:
        """Whether extracted lights add their direct term (module docstring)."""
        return self.kind in ("sh", "sh_ao", "bent", "cpu_reference", "error", "ringing")


def parse_mode(mode: str, lmax: int) -> ParsedMode:
    """Split and check a display mode at band limit ``lmax`` (see the module docstring)."""
    if mode in PLAIN_MODES:
        return ParsedMode(mode)
    kind, _, arg = str(mode).partition(":")
    if kind in ("band", "coeff") and arg.isdigit():
        value = int(arg)
        limit = lmax if kind == "band" else (lmax + 1) ** 2 - 1
        if value > limit:
            raise ValueError(f"display mode {mode!r}: {kind} must be <= {limit} at lmax {lmax}")
        return ParsedMode(kind, value)
    raise ValueError(f"unknown display mode {mode!r}; choose one of {', '.join(DISPLAY_MODES)}")


def mode_fits(mode: str, lmax: int) -> bool:
    """Whether ``mode`` is valid at ``lmax`` (a band or coefficient may not exist)."""
    try:
        parse_mode(mode, lmax)
    except ValueError:
        return False
    return True


def coefficient_mask(mode: ParsedMode, lmax: int) -> np.ndarray:
    """Per-coefficient 1/0 mask selecting what a mode shows, (n,) float64."""
    n = (lmax + 1) ** 2
    mask = np.ones(n)
    if mode.kind == "band":
        mask[:] = 0.0
        mask[mode.arg**2 : (mode.arg + 1) ** 2] = 1.0
    elif mode.kind == "coeff":
        mask[:] = 0.0
        mask[mode.arg] = 1.0
    return mask


def auto_ao_exponent(mode: str, bake_mode: str) -> float:
    """What ``ao_exponent="auto"`` means for a mode on a bake (module docstring)."""
    if mode == "bent" or bake_mode == "unshadowed+ao":
        return 1.0
    return 0.0


@dataclass(frozen=True)
class DisplayState:
    """Every display setting of an SH mesh and the sky, in one immutable value.

    Parameters
    ----------
    lmax : int
        Bands shown (at most what the bake and the light hold).
    mode : str
        One of :data:`DISPLAY_MODES`.
    exposure : float
        Stops: radiance times ``2^exposure``.
    operator : str
        Tone curve, one of :data:`shvis.lighting.tonemap.OPERATORS`.
    gamma : "srgb" or float
        Display encoding: the sRGB curve, or a power law ``x^(1/gamma)``.
    response : CameraResponse or None
        A camera response curve; replaces operator and encoding when set.
    sh_scale : float
        Factor ``s`` on the SH result.
    ao_exponent : "auto" or float
        ``k`` of ``AO^k`` (module docstring).
    albedo : (3,) floats
        Linear RGB albedo ``rho``.
    bent_normals : bool
        Draw the selected mesh's bent normals as glyphs (a view option).
    """

    lmax: int = 4
    mode: str = "sh_ao"
    exposure: float = 0.0
    operator: str = "reinhard"
    gamma: float | str = SRGB
    response: CameraResponse | None = None
    sh_scale: float = 1.0
    ao_exponent: float | str = AUTO
    albedo: tuple[float, float, float] = (1.0, 1.0, 1.0)
    bent_normals: bool = False

    def __post_init__(self) -> None:
        set_ = object.__setattr__  # normalise types in place (frozen)
        if isinstance(self.lmax, bool) or not isinstance(self.lmax, (int, np.integer)):
            raise ValueError(f"lmax must be an integer, got {self.lmax!r}")
        if self.lmax < 0:
            raise ValueError(f"lmax must be >= 0, got {self.lmax}")
        set_(self, "lmax", int(self.lmax))
        parse_mode(self.mode, self.lmax)
        if self.operator not in OPERATORS:
            raise ValueError(
                f"unknown tonemap operator {self.operator!r}; choose one of {', '.join(OPERATORS)}"
            )
        if self.gamma != SRGB:
            if isinstance(self.gamma, str) or self.gamma is None or not float(self.gamma) > 0:
                raise ValueError(f"gamma must be {SRGB!r} or a number > 0, got {self.gamma!r}")
            set_(self, "gamma", float(self.gamma))
        if self.response is not None and not isinstance(self.response, CameraResponse):
            raise ValueError(f"response must be a CameraResponse or None, got {self.response!r}")
        if self.ao_exponent != AUTO:
            if isinstance(self.ao_exponent, str) or self.ao_exponent is None:
                raise ValueError(
                    f"ao_exponent must be {AUTO!r} or a number >= 0, got {self.ao_exponent!r}"
                )
            if not float(self.ao_exponent) >= 0:
                raise ValueError(f"ao_exponent must be >= 0, got {self.ao_exponent}")
            set_(self, "ao_exponent", float(self.ao_exponent))
        albedo = np.broadcast_to(np.asarray(self.albedo, dtype=np.float64), (3,))
        if not np.all(np.isfinite(albedo)) or np.any(albedo < 0):
            raise ValueError(f"albedo must be finite and >= 0, got {self.albedo!r}")
        set_(self, "albedo", tuple(float(a) for a in albedo))
        for name in ("exposure", "sh_scale"):
            value = float(getattr(self, name))
            if not np.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value}")
            set_(self, name, value)
        set_(self, "bent_normals", bool(self.bent_normals))

    def replace(self, **changes) -> DisplayState:
        """A copy with ``changes`` (field names of this class; unknown names raise)."""
        names = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(changes) - names)
        if unknown:
            raise ValueError(
                f"unknown display setting(s) {', '.join(unknown)}; choose from "
                f"{', '.join(sorted(names))}"
            )
        return dataclasses.replace(self, **changes)

    @property
    def parsed(self) -> ParsedMode:
        """The mode, parsed."""
        return parse_mode(self.mode, self.lmax)

    def resolved(self, bake_mode: str, lmax: int | None = None) -> DisplayState:
        """The state one mesh shows: ``"auto"`` made a number, lmax capped at ``lmax``."""
        if bake_mode not in BAKE_MODES:
            raise ValueError(f"bake mode must be one of {', '.join(BAKE_MODES)}, got {bake_mode!r}")
        k = self.ao_exponent
        if k == AUTO:
            k = auto_ao_exponent(self.mode, bake_mode)
        use = self.lmax if lmax is None else min(self.lmax, lmax)
        mode = self.mode if mode_fits(self.mode, use) else "sh_ao"
        return self.replace(ao_exponent=float(k), lmax=use, mode=mode)

    def ao_factor_exponent(self) -> float:
        """The exponent applied in this (resolved) state's mode; 0 where AO is not used."""
        if self.ao_exponent == AUTO:
            raise ValueError("resolve the state first (DisplayState.resolved)")
        return float(self.ao_exponent) if self.parsed.uses_ao else 0.0
