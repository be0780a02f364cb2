"""Loading the GLSL sources of ``shaders/`` and filling their ``${...}`` placeholders.

The files ship inside the wheel as ``shvis/shaders`` (hatch force-include) and are read
with :mod:`importlib.resources`; in a source checkout the top-level ``shaders/`` folder
is used. :func:`render_shader` fails on a missing *and* on an unused key, so a template
and its caller cannot drift apart silently.
"""

from __future__ import annotations

import importlib.resources
import string
from pathlib import Path

from shvis.lighting.tonemap import RESPONSE_LOG2_RANGE, RESPONSE_LUT_SIZE

_CHECKOUT = Path(__file__).resolve().parents[2] / "shaders"


def shader_source(name: str) -> str:
    """The text of ``shaders/<name>`` (installed copy first, then the checkout)."""
    packaged = importlib.resources.files("shvis").joinpath("shaders", name)
    if packaged.is_file():
        return packaged.read_text()
    path = _CHECKOUT / name
    if not path.is_file():
        raise FileNotFoundError(f"shader {name!r} not found in the package or in {_CHECKOUT}")
    return path.read_text()


def strip_header(source: str) -> str:
    """Drop the leading comment header (lines starting ``// ``); VTK tag lines stay."""
    lines = source.splitlines()
    while lines and (lines[0].startswith("// ") or lines[0] == "//"):
        lines.pop(0)
    return "\n".join(lines) + "\n"


def render_shader(name: str, **values: str) -> str:
    """Fill a template's ``${key}`` placeholders; every key must be used exactly as given.

    The file's header comment is dropped: VTK substitutes its tags everywhere, comments
    included, so only code goes into VTK's shaders.
    """
    template = string.Template(strip_header(shader_source(name)))
    wanted = set(template.get_identifiers())
    given = set(values)
    if wanted - given:
        raise KeyError(f"{name}: missing values for {sorted(wanted - given)}")
    if given - wanted:
        raise KeyError(f"{name}: unused values {sorted(given - wanted)}")
    return template.substitute(values)


def tonemap_library() -> str:
    """The shared tonemap functions (``shaders/tonemap.glsl``) with the LUT constants."""
    lo, hi = RESPONSE_LOG2_RANGE
    return render_shader(
        "tonemap.glsl", lut_size=str(RESPONSE_LUT_SIZE), lut_lo=f"({lo!r})", lut_hi=f"({hi!r})"
    )


def attribute_inputs(n_chunks: int) -> str:
    """Generated -- do not edit: ``in vec4 shvisC<k>;`` for every attribute chunk."""
    return "\n".join(f"in vec4 shvisC{k};" for k in range(n_chunks))


def attribute_gather(n_slots: int) -> str:
    """Generated -- do not edit: copy the vec4 chunks into ``shvisT[0 .. n_slots-1]``."""
    return "\n".join(f"  shvisT[{i}] = shvisC{i // 4}.{'xyzw'[i % 4]};" for i in range(n_slots))


def dot_product(n_coeffs: int) -> str:
    """Generated -- do not edit: ``shvisRadiance = sum_i T_i L'_i``, one line per coefficient.

    Constant indices, not a loop: llvmpipe keeps ``shvisT`` and the light in registers
    instead of indexing arrays in memory (``shvis bench render`` measures the difference).
    """
    return "\n".join(
        f"    shvisRadiance += shvisT[{i}] * vec3(shvisLight[{3 * i}], shvisLight[{3 * i + 1}], "
        f"shvisLight[{3 * i + 2}]);"
        for i in range(n_coeffs)
    )


def texture_inputs() -> str:
    """Generated -- do not edit: the vertex-id attribute and the coefficient texture."""
    return "in float shvisVertexId;\nuniform sampler2D shvisCoeffTex;"


def texture_gather(n_chunks: int, width: int) -> str:
    """Generated -- do not edit: fetch vertex ``id``'s ``n_chunks`` texels (row-wrapped)."""
    return "\n".join(
        [
            f"  int shvisBase = int(shvisVertexId + 0.5) * {n_chunks};",
            f"  for (int k = 0; k < {n_chunks}; ++k)",
            "  {",
            "    int texel = shvisBase + k;",
            f"    vec4 c = texelFetch(shvisCoeffTex, ivec2(texel % {width}, texel / {width}), 0);",
            "    shvisT[4 * k] = c.x; shvisT[4 * k + 1] = c.y;",
            "    shvisT[4 * k + 2] = c.z; shvisT[4 * k + 3] = c.w;",
            "  }",
        ]
    )
