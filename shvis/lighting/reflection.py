"""Mirror reflections of the environment with a Schlick Fresnel term (thesis 6.3.1).

A :class:`Material` gives a part (by ``part_id``) a specular layer: per vertex, with ``v``
the unit direction to the eye and ``n`` the normal,

``F = s (F0 + (1 - F0) (1 - max(0, n . v))^5)`` (Schlick 1994; ``F = s F0`` facing the
eye, ``F = s`` at grazing incidence), ``r = reflect(-v, n) = 2 (n . v) n - v``, and the
exitant radiance ``(1 - F) diffuse + F L_env(r)`` -- the environment looked up along the
reflected ray (the same bilinear lat-long lookup on the CPU and, as a float texture, in
the shader). ``s`` (``specular``) scales the whole layer: 0 is a purely diffuse part.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Material:
    """A part's specular layer: ``f0`` (reflectance facing the eye) and ``specular`` weight.

    Chrome is about ``Material(0.9)``, car paint's clear coat ``Material(0.04)``.
    """

    f0: float = 0.04
    specular: float = 1.0

    def __post_init__(self) -> None:
        for name in ("f0", "specular"):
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
    """Per-vertex ``(f0, specular)`` (N, 2) from each vertex's part (0, 0 without one)."""
    out = np.zeros((len(part_ids), 2))
    for part, material in materials.items():
        mask = np.asarray(part_ids) == part
        out[mask] = (material.f0, material.specular)
    return out
