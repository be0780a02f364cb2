"""Mirror reflections of the environment with a Schlick Fresnel term (thesis 6.3.1).

A :class:`Material` gives a part (by ``part_id``) a specular layer: per vertex, with ``v``
the unit direction to the eye and ``n`` the normal,

``F = s (F0 + (1 - F0) (1 - max(0, n . v))^5)`` (Schlick 1994; ``F = s F0`` facing the
eye, ``F = s`` at grazing incidence), ``r = reflect(-v, n) = 2 (n . v) n - v``, and the
exitant radiance ``(1 - F) diffuse + F L_env(r)`` -- the environment looked up along the
reflected ray (the same bilinear lat-long lookup on the CPU and, as a float texture, in
the shader). ``s`` (``specular``) scales the whole layer: 0 is a purely diffuse part.

**Glass** (figures 21-22: windows): ``transmission t`` lets that fraction of what is not
reflected through, so the surface shows ``F L_env(r) + (1 - F)(1 - t) diffuse`` over
``(1 - F) t`` of what lies behind it: drawn with opacity ``alpha = 1 - (1 - F) t`` and
colour ``(F L_env(r) + (1 - F)(1 - t) diffuse) / alpha`` (blended after tone mapping, as
VTK blends; thin glass: no refraction, no tint). ``t = 0`` is the opaque mirror above.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Material:
    """A part's specular layer: ``f0``, ``specular`` weight and ``transmission``.

    ``f0`` is the reflectance facing the eye; ``transmission`` (glass) the share of the
    unreflected light that passes through. Chrome is about ``Material(0.9)``, car
    paint's clear coat ``Material(0.04)``, a window ``Material(0.04, transmission=0.9)``.
    """

    f0: float = 0.04
    specular: float = 1.0
    transmission: float = 0.0

    def __post_init__(self) -> None:
        for name in ("f0", "specular", "transmission"):
            value = float(getattr(self, name))
            if not 0.0 <= value <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {value}")


def schlick(f0, cos_theta) -> np.ndarray:
    """Schlick's Fresnel reflectance ``F0 + (1 - F0) (1 - cos)^5`` (cos clamped to [0, 1])."""
    c = np.clip(np.asarray(cos_theta, dtype=np.float64), 0.0, 1.0)
    return np.asarray(f0, dtype=np.float64) + (1.0 - np.asarray(f0, np.float64)) * (1.0 - c) ** 5


def reflect(to_eye: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Mirror directions (N, 3) ``2 (n . v) n - v`` of unit ``to_eye`` about unit normals."""
    v = np.asarray(to_eye, dtype=np.float64)
    n = np.asarray(normals, dtype=np.float64)
    return 2.0 * np.einsum("ij,ij->i", n, v)[:, None] * n - v


def part_materials(part_ids: np.ndarray, materials: dict[int, Material]) -> np.ndarray:
    """Per-vertex ``(f0, specular, transmission)`` (N, 3) by part (zeros without one)."""
    out = np.zeros((len(part_ids), 3))
    for part, material in materials.items():
        mask = np.asarray(part_ids) == part
        out[mask] = (material.f0, material.specular, material.transmission)
    return out


def glass_opacity(fresnel: np.ndarray, transmission: np.ndarray) -> np.ndarray:
    """Opacity ``1 - (1 - F) t`` of a surface reflecting ``F`` and passing ``t`` of the rest."""
    return 1.0 - (1.0 - np.asarray(fresnel, float)) * np.asarray(transmission, float)
