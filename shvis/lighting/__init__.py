"""``shvis.lighting``: HDR environments, their SH projection, irradiance and tonemapping.

Frames: :mod:`shvis.lighting.frames` (Y-up, Mitsuba's lat-long mapping).
"""

from shvis.lighting.environment import Environment
from shvis.lighting.hdr_io import BadPixelWarning
from shvis.lighting.lights import DirectionalLight, LightSplit, extract_lights
from shvis.lighting.local import RectLight, SphereLight
from shvis.lighting.reflection import Material

__all__ = [
    "BadPixelWarning",
    "DirectionalLight",
    "Environment",
    "LightSplit",
    "Material",
    "RectLight",
    "SphereLight",
    "extract_lights",
]
