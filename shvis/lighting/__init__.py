"""``shvis.lighting``: HDR environments, their SH projection, irradiance and tonemapping.

Frames: :mod:`shvis.lighting.frames` (Y-up, Mitsuba's lat-long mapping).
"""

from shvis.lighting.environment import Environment
from shvis.lighting.hdr_io import BadPixelWarning

__all__ = ["BadPixelWarning", "Environment"]
