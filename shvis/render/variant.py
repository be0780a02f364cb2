"""Compile-time choices of the SH and sky programs: which branches a display state takes.

A shader compiler for SIMD lanes (llvmpipe here, and GPUs alike) runs both sides of a
branch on a uniform, masked, unless the condition is a constant it can fold. Measured on
the SH vertex shader (200k vertices, lmax 4, 1024 x 768, llvmpipe): the branches on the
mode and tone uniforms cost more than the dot product itself (``shvis bench render``
records the frame time; the uniform-branch program was 1.4x the specialised one).

So the *path* a state takes is compiled in as ``const`` values: what the vertex shader
computes (transfer, AO or bent normal), signed display or not, AO applied or not, the
tone operator, sRGB or a power law, the camera response or not. Every *number* stays a
uniform (exposure, gamma, AO exponent, scale, albedo, the light): changing it compiles
nothing. VTK's shader cache keeps each compiled program by its source, so a variant seen
before is a lookup, not a compile.
"""

from __future__ import annotations

from dataclasses import dataclass

from shvis.lighting.tonemap import OPERATORS, SRGB
from shvis.shading.display import DisplayState, TransferKind

#: Shader ids of the tone operators (``shvisOperator`` in ``shaders/tonemap.glsl``).
OPERATOR_IDS = {name: i for i, name in enumerate(OPERATORS)}
#: Shader ids of the transfer kinds (``shvisKind`` in ``shaders/sh_vertex_impl.glsl``).
KIND_IDS = {TransferKind.TRANSFER: 0, TransferKind.AO: 1, TransferKind.BENT: 2}


def _constants(values: dict[str, int | bool]) -> str:
    """``const <type> <name> = <value>;`` lines from ``{"<type> <name>": value}``."""
    return "\n".join(
        f"const {decl} = {str(value).lower() if isinstance(value, bool) else value};"
        for decl, value in values.items()
    )


@dataclass(frozen=True)
class ToneVariant:
    """The tonemap's branches (``shaders/tonemap.glsl``).

    ``operator``: :data:`OPERATOR_IDS` value; ``power_gamma``:
    ``x^(1/gamma)`` instead of sRGB; ``response``: a camera response LUT replaces both.
    """

    operator: int
    power_gamma: bool
    response: bool

    def glsl(self) -> str:
        """The ``const`` declarations the tonemap's callers pass on."""
        return _constants(
            {
                "int shvisOperator": self.operator,
                "bool shvisPowerGamma": self.power_gamma,
                "bool shvisResponse": self.response,
            }
        )


@dataclass(frozen=True)
class ShadingVariant:
    """The SH vertex shader's branches (``shaders/sh_vertex_impl.glsl``).

    ``kind``: :data:`KIND_IDS` value (0 ``T . L'``, 1 AO grey,
    2 bent normal); ``signed``: the diverging map of band and coefficient views;
    ``ao``: what multiplies the radiance -- 0 nothing, 1 ``AO`` itself (k = 1, the
    thesis' SH x AO and bent normals: no ``pow``), 2 ``AO^k`` (k the uniform).
    """

    kind: int
    signed: bool
    ao: int
    tone: ToneVariant

    def glsl(self) -> str:
        """The ``const`` declarations of this variant."""
        own = {"int shvisKind": self.kind, "bool shvisSigned": self.signed}
        return _constants({**own, "int shvisAoPower": self.ao}) + "\n" + self.tone.glsl()


def tone_variant(state: DisplayState) -> ToneVariant:
    """The tonemap branches of ``state``."""
    return ToneVariant(
        operator=OPERATOR_IDS[state.operator],
        power_gamma=state.gamma != SRGB,
        response=state.response is not None,
    )


def _ao_variant(exponent: float) -> int:
    """0 without AO, 1 for ``AO^1``, 2 for another exponent (see :class:`ShadingVariant`)."""
    if exponent == 0.0:
        return 0
    return 1 if exponent == 1.0 else 2


def shading_variant(state: DisplayState) -> ShadingVariant:
    """The SH program branches of a resolved ``state``."""
    parsed = state.parsed
    return ShadingVariant(
        kind=KIND_IDS[parsed.shader_kind],
        signed=parsed.signed,
        ao=_ao_variant(state.ao_factor_exponent()),
        tone=tone_variant(state),
    )
