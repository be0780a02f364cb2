"""Whether a map holds a dominant light, and so which light model a picture starts with.

Pure SH at the bands a display shows cannot hold a compact source's shadow: a sun's
shadow comes out as a faint, coloured dimming (the sky's blue where the sun's white
was taken away too little). The hybrid -- the map's bright regions as shadowed lights
(:func:`~shvis.lighting.lights.extract_lights`) plus the residual's SH -- draws it.
:func:`default_lights` says which of the two a newly opened map gets.

The rule: a map holds a dominant light when the brightest region
:func:`~shvis.lighting.lights.extract_lights` finds carries at least
:data:`DOMINANT_FLUX_SHARE` of the map's luminance flux ``int Y dw``. Then the picture
shows every light that function keeps (each at least
:data:`~shvis.lighting.lights.MIN_FLUX_SHARE` of the flux, at most ``most``), otherwise
none (pure SH).
"""

from __future__ import annotations

from dataclasses import dataclass

from shvis.lighting.environment import Environment
from shvis.lighting.lights import extract_lights
from shvis.lighting.tonemap import REC709

#: A light is dominant from this share of the map's luminance flux on.
#:
#: Why 1/5: take a compact light of flux share ``f`` and spread the rest of the map evenly
#: over the sphere. A surface facing the light gets ``f Phi`` from it and ``(1 - f) Phi / 4``
#: from the rest (``pi L`` of the hemisphere it sees, ``L = (1 - f) Phi / 4 pi``), so its
#: shadow takes away ``4 f / (1 + 3 f)`` of its irradiance. From ``f = 1/5`` on that is at
#: least one half: the shadow is a stop or more darker than the lit side -- a shadow
#: anyone sees, and the one pure SH blurs away. The built-in sun sky's sun carries about a
#: third of its flux; a sun behind clouds, a few per cent.
DOMINANT_FLUX_SHARE = 0.2


@dataclass(frozen=True)
class LightChoice:
    """What :func:`default_lights` found: the lights to show and why.

    ``count``: lights to take out of the map (0: pure SH); ``share``: the brightest
    light's share of the map's luminance flux (0 without any); ``found``: lights
    :func:`~shvis.lighting.lights.extract_lights` kept (at most ``most``).
    """

    count: int
    share: float
    found: int

    @property
    def dominant(self) -> bool:
        """Whether the brightest light reaches :data:`DOMINANT_FLUX_SHARE`."""
        return self.count > 0

    def message(self) -> str:
        """One line for the status bar and the log."""
        if self.dominant:
            plural = "s" * (self.count != 1)
            return (
                f"sun found ({self.share:.0%} of the map's light): showing {self.count} "
                f"light{plural} + SH; Lights: none for pure SH"
            )
        if self.found:
            return (
                f"no dominant light (the brightest holds {self.share:.1%} of the map's light, "
                f"under {DOMINANT_FLUX_SHARE:.0%}): showing pure SH"
            )
        return "no bright light in the map: showing pure SH"


def default_lights(env: Environment, most: int = 8) -> LightChoice:
    """The light model a picture of ``env`` starts with (module docstring: the rule).

    Deterministic: a function of the map's texels alone.
    """
    if most < 1:
        raise ValueError(f"most must be >= 1, got {most}")
    split = extract_lights(env, max_lights=most)
    if not split.lights:
        return LightChoice(0, 0.0, 0)
    _, omega, radiance = env.texels()
    total = float((radiance @ REC709) @ omega)
    share = float(split.lights[0].irradiance @ REC709) / total if total > 0 else 0.0
    count = len(split.lights) if share >= DOMINANT_FLUX_SHARE else 0
    return LightChoice(count, share, len(split.lights))
