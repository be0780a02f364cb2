"""What ``shvis env info`` prints: resolution, layout, range, bad pixels, SH and the band count."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from shvis.lighting.bands import band_spectrum, choose_lmax
from shvis.lighting.environment import Environment
from shvis.lighting.synthetic import sun_sky

#: Name that stands for the built-in synthetic sun-and-sky environment on the command line.
BUILTIN_SKY = "sky"


def load_environment(spec: str, up: str = "y", layout: str | None = None) -> Environment:
    """A file path, or ``"sky"`` for the built-in sun and sky (1024 x 512)."""
    if spec == BUILTIN_SKY and not Path(spec).exists():
        return sun_sky().to_environment(1024)
    return Environment.load(spec, layout=layout, up=up)


def describe(env: Environment, lmax: int = 4, tol: float = 0.01) -> dict:
    """A JSON-ready summary of an environment."""
    light = env.project(lmax)
    spectrum = band_spectrum(light)
    irr = choose_lmax(env, purpose="irradiance", tol=tol)
    return {
        "source": env.source,
        "kind": env.kind,
        "resolution": list(env.resolution),
        "statistics": env.statistics(),
        "bad_pixels": {
            "nan": env.bad_pixels.nan,
            "inf": env.bad_pixels.inf,
            "negative": env.bad_pixels.negative,
        },
        "lmax": lmax,
        "coefficients_rgb": np.round(light, 6).tolist(),
        "energy_per_band": spectrum.per_band.tolist(),
        "recommended_lmax_irradiance": {
            "lmax": irr.lmax,
            "tol": tol,
            "mean_error": irr.mean_error,
            "max_error": irr.max_error,
            "reached": irr.reached,
            "ringing_minimum": irr.ringing_minimum,
            "window": irr.window,
        },
    }


def format_report(info: dict) -> str:
    """Human-readable text of :func:`describe`'s result."""
    s = info["statistics"]
    w, h = info["resolution"]
    rec = info["recommended_lmax_irradiance"]
    lines = [
        f"{info['source']}",
        f"  layout      {info['kind']}, {w} x {h}"
        + (" per face" if info["kind"] == "cube" else ""),
        f"  luminance   min {s['min']:.4g}  max {s['max']:.4g}  mean {s['mean']:.4g}  "
        f"dynamic range {s['dynamic_range_stops']:.1f} stops",
        f"  bad pixels  NaN {info['bad_pixels']['nan']}  Inf {info['bad_pixels']['inf']}  "
        f"negative {info['bad_pixels']['negative']} (clamped)",
        f"  SH l<={info['lmax']}    L00 = {info['coefficients_rgb'][0]}",
        "  energy/band " + " ".join(f"{e:.3g}" for e in info["energy_per_band"]),
        f"  irradiance  lmax {rec['lmax']} for {rec['tol']:.0%}: mean {rec['mean_error']:.2%}, "
        f"max {rec['max_error']:.2%}" + ("" if rec["reached"] else " (not reached)"),
    ]
    if rec["ringing_minimum"] < 0:
        lines.append(
            f"  ringing     irradiance minimum {rec['ringing_minimum']:.3g}; "
            f"window '{rec['window']}' removes it"
        )
    return "\n".join(lines)
