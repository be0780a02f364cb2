"""What a baked mesh carries out of shvis: its lit colours, its transfer and the light.

:func:`baked_light` gathers, for one baked mesh under one environment, everything an
outside renderer needs to show it (the file format is :mod:`shvis.export.gltf`'s business):

* ``colors`` (N, 3) float32: linear RGB ``albedo x E``, with ``E`` the shadowed irradiance of
  the ``sh_ao`` model computed as the CPU reference does
  (:func:`shvis.shading.shade.model_irradiance`: ``E = pi (T . L) AO^k`` plus, with
  extracted lights, ``sum_j E_j C_j``; W m^-2 when the map is in W m^-2 sr^-1). Negative
  irradiance (SH ringing) is written as 0, as every display clamps it;
* ``transfer`` (N, 4K) float32: the baked ``T_i`` zero-padded to whole vec4s, K =
  ``ceil((lmax+1)^2 / 4)``: coefficient i is component ``i % 4`` of vec4 ``i // 4``;
* ``ao`` (N,) float32 and the exponent ``k`` the colours used (0 for shadowed bakes);
* ``metered_exposure`` (in the extras): the stops that bring ``COLOR_0`` to the workbench's
  metered brightness (:func:`~shvis.lighting.irradiance.auto_exposure` of the map, less
  ``log2 pi``: the meter reads radiance ``albedo E / pi``, ``COLOR_0`` is ``albedo E``);
* ``extras``: a JSON-ready dict -- the map's SH (world frame, for relighting), the residual
  SH and the lights when lights were taken out, the bake settings, units and conventions.
  A key is left out rather than empty (``lights`` only with lights, ``source_hash`` only
  when the bake has one): glTF writers, pygltflib among them, drop empty values.

Frames: shvis' world is right-handed with +Y up, glTF's too, so positions, normals and
directions go out unchanged; the mesh's object frame is the world frame.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import pyvista as pv

from shvis.bake.baked import BakedMesh
from shvis.bake.light_visibility import light_visibility
from shvis.lighting.environment import Environment
from shvis.lighting.irradiance import auto_exposure
from shvis.lighting.lights import BASE_SHADOW_RAYS, extract_lights, shadow_ray_count
from shvis.shading.display import DisplayState
from shvis.shading.shade import ObjectLight, model_irradiance

#: Version of the ``extras`` layout below; a reader checks it.
FORMAT_VERSION = 1
#: Components per packed transfer attribute (a vec4).
PACK = 4

CONVENTIONS = {
    "sh_index": "flat index i = l(l+1) + m, (lmax+1)^2 coefficients",
    "sh_basis": "real orthonormal SH with the Condon-Shortley phase, polar axis +Z: "
    "Y_1,-1 = -0.4886 y, Y_1,0 = +0.4886 z, Y_1,1 = -0.4886 x",
    "transfer": "T_i = (1/pi) int V(w) max(0, n.w) Y_i(w) dw per vertex; exitant radiance of "
    "albedo rho is rho sum_i L_i T_i; coefficient i is component i % 4 of attribute "
    "_SH_T{i // 4}, zeros past the last coefficient",
    "color_0": "albedo x shadowed irradiance E = pi (sum_i L_i T_i) AO^k + sum_j E_j C_j, "
    "linear RGB, not clamped above, negative values written as 0",
    "rotation": "the map turned by R has SH coefficients rotate(L, R), those of L(R^T w); "
    "a yaw turns it by Ry(yaw) about +Y",
    "frame": "right-handed, +Y up (shvis' world and glTF's, no conversion); the object "
    "frame is the world frame",
    "colors": "linear",
}
UNITS = {
    "positions": "the mesh's own units, written unchanged",
    "sh": "radiance of the map, in its own linear units (W m^-2 sr^-1 for a calibrated map)",
    "color_0": "irradiance (pi x the map's radiance units) times the unitless albedo",
    "light_irradiance": "int (L - fill) dw over the light's texels, irradiance units",
    "angles": "radians",
}


@dataclass(frozen=True)
class BakedLight:
    """A baked mesh's lit colours, packed transfer and light (module docstring)."""

    name: str
    positions: np.ndarray
    normals: np.ndarray
    triangles: np.ndarray
    colors: np.ndarray
    transfer: np.ndarray
    ao: np.ndarray
    extras: dict

    @property
    def transfer_vectors(self) -> int:
        """K: how many vec4s hold the transfer."""
        return self.transfer.shape[1] // PACK


def transfer_vec4_count(lmax: int) -> int:
    """vec4 attributes that hold the ``(lmax+1)^2`` coefficients of band limit ``lmax``."""
    return -(-((lmax + 1) ** 2) // PACK)


def baked_light(
    mesh: pv.PolyData,
    env: Environment,
    max_lights: int = 0,
    albedo: tuple[float, float, float] = (1.0, 1.0, 1.0),
    name: str = "mesh",
) -> BakedLight:
    """Everything :mod:`shvis.export.gltf` writes of ``mesh`` (a bake) lit by ``env``.

    ``max_lights`` > 0 takes up to that many lights out of the map
    (:func:`~shvis.lighting.lights.extract_lights`); their shadows are traced with the
    display's shadow rays (:func:`~shvis.bake.light_visibility.light_visibility`) and the
    residual's SH lights the rest. ``albedo``: linear RGB in [0, 1] multiplying the
    irradiance.
    """
    baked = BakedMesh.from_polydata(mesh)
    settings = baked.settings
    if settings is None:
        raise ValueError(f"{name}: the bake carries no complete bake settings")
    lmax = baked.lmax
    state = DisplayState(lmax=lmax, albedo=albedo).resolved(baked.mode, lmax)
    env_sh = env.project(lmax)
    light_extras: dict = {"source": env.source, "sh": _json_floats(env_sh)}
    if max_lights > 0:
        split = extract_lights(env, max_lights=max_lights)
        residual = split.residual_sh(lmax)
        lit = ObjectLight(residual, split.lights, light_visibility(baked.polydata, split.lights))
        light_extras["residual_sh"] = _json_floats(residual)
        light_extras["lights"] = [
            {
                "direction": _json_floats(light.direction),
                "radius": float(light.radius),
                "irradiance": _json_floats(light.irradiance),
                "shadow_rays": shadow_ray_count(light, BASE_SHADOW_RAYS),
            }
            for light in split.lights
        ]
    else:
        lit = ObjectLight(env_sh)
    irradiance = model_irradiance(baked.polydata, lit, state)
    colors = np.maximum(irradiance, 0.0) * np.asarray(state.albedo)
    n = (lmax + 1) ** 2
    transfer = np.zeros((baked.n_points, PACK * transfer_vec4_count(lmax)), np.float32)
    transfer[:, :n] = baked.transfer
    extras = {
        "format": FORMAT_VERSION,
        "lmax": lmax,
        "albedo": list(state.albedo),
        "ao_exponent": state.ao_factor_exponent(),
        "metered_exposure": auto_exposure(env_sh, state.albedo) - float(np.log2(np.pi)),
        "light": light_extras,
        "bake": asdict(settings),
        "conventions": CONVENTIONS,
        "units": UNITS,
    }
    if baked.source_hash:
        extras["source_hash"] = baked.source_hash
    return BakedLight(
        name=name,
        positions=np.asarray(baked.polydata.points, np.float32),
        normals=np.asarray(baked.normals, np.float32),
        triangles=np.asarray(baked.polydata.regular_faces, np.uint32),
        colors=colors.astype(np.float32),
        transfer=transfer,
        ao=np.asarray(baked.ao, np.float32),
        extras=extras,
    )


def _json_floats(values: np.ndarray) -> list:
    """An array as nested lists of Python floats (JSON), full double precision."""
    return np.asarray(values, dtype=np.float64).tolist()
