"""The GPU budget of an SH actor: what a bake needs of an OpenGL context, and whether it fits.

Every count here is in the units OpenGL limits them in (:class:`~shvis.render.gl.GLLimits`):

* **slots** -- float32 values per vertex: the n = (lmax+1)^2 transfer coefficients, then
  :data:`EXTRA_SLOTS` (AO and the bent normal), the extracted lights' direct irradiance
  (R, G and B: three slots with any light),
  and ``extra_slots`` more (a second keyframe's set, :data:`MIRROR_SLOTS` for mirrors);
* **chunks** -- vec4 vertex attributes (or RGBA texels) those slots fill, four slots each
  (:func:`n_chunks_for`); two attributes more are VTK's position and normal;
* **uniform components** -- floats of the vertex shader's uniforms: the light (3 n), the
  bent normal's band weights (lmax+1), three per light, ``3 n + 4`` per near lamp and one
  lamp strength, plus :data:`RESERVED_UNIFORM_COMPONENTS` for VTK's own
  (:func:`uniform_components`).

A bake takes the ``"attributes"`` path when its chunks fit the vertex attributes, else the
``"texture"`` path: a float RGBA texture of :func:`texture_width` texels a row, read by
vertex id. :func:`check_gpu_fit` picks the path, or raises ``ValueError`` with the
estimate and the limit, before anything is built.
"""

from __future__ import annotations

from shvis.render.gl import GLLimits

#: Where a bake's vertex data goes: chosen by the budget, or forced.
PATHS = ("auto", "attributes", "texture")

#: Slots per vertex beside the n transfer coefficients: AO and the bent normal (3).
EXTRA_SLOTS = 4

#: Slots of a mirror part's vertex: the normal (3), f0, the specular weight, transmission.
MIRROR_SLOTS = 6

#: Vertex uniform components kept free for VTK's own uniforms (matrices, ids, ...).
RESERVED_UNIFORM_COMPONENTS = 256

#: Row length of the coefficient texture (at most the context's texture size).
TEXTURE_WIDTH = 8192

#: Extracted lights one program takes at most.
MAX_LIGHTS = 16
#: Near lamps one program takes at most.
MAX_LAMPS = 8


def n_chunks_for(lmax: int, n_lights: int = 0) -> int:
    """vec4 chunks per vertex: transfer, AO, bent normal, the lights' direct slots.

    ``n_lights`` counts every slot beyond those (the lights' and any ``extra_slots``).
    """
    return -(-((lmax + 1) ** 2 + EXTRA_SLOTS + n_lights) // 4)


def uniform_components(lmax: int, n_lights: int = 0, lamps: int = 0) -> int:
    """Vertex uniform components the SH program needs (light, band weights, lights, lamps)."""
    n = (lmax + 1) ** 2
    lamp_components = (3 * n + 4) * lamps + 1 if lamps else 0
    return 3 * n + (lmax + 1) + 3 * n_lights + lamp_components + RESERVED_UNIFORM_COMPONENTS


def max_gpu_lmax(limits: GLLimits) -> int:
    """The largest lmax whose uniforms fit ``limits``."""
    lmax = 0
    while uniform_components(lmax + 1) <= limits.vertex_uniform_components:
        lmax += 1
    return lmax


def texture_width(limits: GLLimits) -> int:
    """Texels per row of the coefficient texture in this context."""
    return min(TEXTURE_WIDTH, limits.texture_size)


def check_gpu_fit(
    lmax: int,
    n_points: int,
    limits: GLLimits,
    path: str,
    n_lights: int = 0,
    extra_slots: int = 0,
    lamps: int = 0,
) -> str:
    """The path (``"attributes"`` or ``"texture"``) lmax takes here.

    ``n_lights`` direct-term slots of the extracted lights (3, R G B, with any light) and
    ``extra_slots`` (a second keyframe, mirror materials) add to the vertex data; ``lamps``
    near lamps to the uniforms.

    Raises ``ValueError`` saying why this context cannot show it, with the estimate and
    the limit.
    """
    if path not in PATHS:
        raise ValueError(f"path must be one of {', '.join(PATHS)}, got {path!r}")
    if not 0 <= n_lights <= MAX_LIGHTS:
        raise ValueError(f"at most {MAX_LIGHTS} direct-term slots per mesh, got {n_lights}")
    if not 0 <= lamps <= MAX_LAMPS:
        raise ValueError(f"at most {MAX_LAMPS} near lamps per mesh, got {lamps}")
    n = (lmax + 1) ** 2
    need = uniform_components(lmax, n_lights, lamps)
    if need > limits.vertex_uniform_components:
        raise ValueError(
            f"lmax {lmax} needs {n} coefficients per vertex and {need} vertex uniform "
            f"components; this OpenGL context has {limits.vertex_uniform_components} "
            f"(lmax <= {max_gpu_lmax(limits)} here)"
        )
    chunks = n_chunks_for(lmax, n_lights + extra_slots)
    max_attr = limits.vertex_attribs - 2  # position and normal
    if path == "auto":
        path = "attributes" if chunks <= max_attr else "texture"
    if path == "attributes" and chunks > max_attr:
        raise ValueError(
            f"lmax {lmax} needs {chunks} vec4 attributes; at most {max_attr} fit "
            f"(lmax <= 6 with {limits.vertex_attribs} attributes): use path='texture'"
        )
    if path == "texture":
        width = texture_width(limits)
        rows = -(-n_points * chunks // width)
        if rows > limits.texture_size:
            raise ValueError(
                f"lmax {lmax} on {n_points} vertices needs {n_points * chunks} texels; a "
                f"{width} x {limits.texture_size} texture holds {width * limits.texture_size}"
            )
    return path
