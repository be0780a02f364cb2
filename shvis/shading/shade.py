"""CPU reference shading: what the GPU shader computes, in numpy.

:func:`shade` is the PRT dot product ``c = albedo (T . L) AO^k`` per vertex and channel;
:func:`shade_display` evaluates every display mode of :mod:`shvis.shading.display` and
:func:`display_colors` tonemaps it to the 8-bit colours the ``cpu_reference`` actor draws.
All light coefficients and lights here are in the mesh's own (object) frame.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import pyvista as pv

from shvis.bake.baked import BakedMesh
from shvis.bake.light_visibility import light_irradiance
from shvis.lighting.environment import Environment
from shvis.lighting.local import LocalLighting
from shvis.lighting.reflection import glass_opacity, reflect, schlick
from shvis.lighting.tonemap import REC709, diverging, to_uint8, tonemap
from shvis.sh.conventions import check_coeffs, lmax_of
from shvis.sh.zonal import clamped_cosine_zh, rotate_zonal
from shvis.shading.display import RINGING_COLOR, DisplayState, auto_ao_exponent, coefficient_mask


class LmaxWarning(UserWarning):
    """Transfer and light had different band limits; the longer was truncated."""


def default_ao_exponent(mesh: pv.PolyData, mode: str = "sh_ao") -> float:
    """``ao_exponent="auto"`` for ``mode`` on this bake (see :mod:`shvis.shading.display`)."""
    return auto_ao_exponent(mode, BakedMesh.from_polydata(mesh).mode)


def shade(
    mesh: pv.PolyData,
    light: np.ndarray,
    albedo=1.0,
    ao_exponent: float | None = None,
    lmax: int | None = None,
) -> np.ndarray:
    """Exitant radiance (N, 3) float64 of every vertex under object-frame light (n^2, 3).

    ``albedo`` is a scalar or RGB triple; ``ao_exponent`` defaults to the ``sh_ao`` mode's
    automatic value for this bake; ``lmax`` (default: the smaller of the two band limits)
    truncates both transfer and light. Mismatched band limits warn once.
    """
    baked = BakedMesh.from_polydata(mesh)
    transfer = baked.transfer.astype(np.float64)
    light = check_coeffs(light)
    lt, ll = lmax_of(transfer.shape[1]), lmax_of(light.shape[0])
    use = min(lt, ll) if lmax is None else lmax
    if use > min(lt, ll):
        raise ValueError(f"lmax {use} exceeds the bake ({lt}) or the light ({ll})")
    if lmax is None and lt != ll:
        warnings.warn(
            f"transfer has lmax {lt}, light lmax {ll}: using {use}", LmaxWarning, stacklevel=2
        )
    n = (use + 1) ** 2
    radiance = transfer[:, :n] @ (light[:n] if light.ndim == 2 else light[:n, None])
    k = default_ao_exponent(mesh) if ao_exponent is None else ao_exponent
    if k:
        radiance *= np.asarray(baked.ao, dtype=np.float64)[:, None] ** k
    return radiance * np.broadcast_to(np.asarray(albedo, dtype=np.float64), (3,))


def bent_transfer(bent: np.ndarray, lmax: int) -> np.ndarray:
    """Unshadowed transfer (N, n) along the bent normals: the clamped cosine about each.

    ``T_lm(b) = (1/pi) sqrt(4 pi / (2l+1)) z_l Y_lm(b)``; zero rows stay zero.
    """
    bent = np.asarray(bent, dtype=np.float64)
    out = np.zeros((len(bent), (lmax + 1) ** 2))
    ok = np.linalg.norm(bent, axis=1) > 0.5
    if ok.any():
        out[ok] = rotate_zonal(clamped_cosine_zh(lmax), bent[ok]) / np.pi
    return out


@dataclass(frozen=True)
class ObjectLight:
    """Everything that lights one mesh, in its object frame.

    ``sh`` (n, 3): the SH light (the residual's when lights were taken out); ``lights``:
    extracted :class:`~shvis.lighting.DirectionalLight` s with their cosine ``visibility``
    (N, K), adding the direct term in the modes that show it; ``local``: the near lamps
    (:class:`~shvis.lighting.local.LocalLighting` each), adding ``w_v (T . L_lamp)`` per
    lamp to the SH part in the transfer modes (``shaders/sh_local_impl.glsl``).
    """

    sh: np.ndarray
    lights: tuple = ()
    visibility: np.ndarray | None = None
    local: tuple[LocalLighting, ...] = ()
    mirror: Mirror | None = None


@dataclass(frozen=True)
class Mirror:
    """The specular layer of :mod:`shvis.lighting.reflection`, object frame.

    ``env``: the environment turned into the object frame; ``eye`` (3,): the camera's
    position; ``materials`` (N, 3): each vertex's ``(f0, specular, transmission)``;
    ``near``: what the object sees of its neighbours (:func:`neighbour_layers`), shown over
    ``env``.
    """

    env: Environment
    eye: np.ndarray
    materials: np.ndarray
    near: tuple[Environment, Environment] | None = None


def neighbour_layers(rgba: np.ndarray, to_object: np.ndarray) -> tuple[Environment, Environment]:
    """A world lat-long premultiplied RGBA map as two environments in the object frame.

    ``(rgb, alpha)``, each looked up bilinearly like the GPU's texture; ``to_object``:
    ``R_obj^T``. See :func:`shvis.shading.neighbours.neighbour_view`.
    """
    # the neighbours' own shading may ring a little below zero (SH): no radiance is negative
    rgba = np.maximum(np.asarray(rgba, dtype=np.float32), 0.0)
    rgb = Environment.from_array(rgba[..., :3], "latlong")
    alpha = Environment.from_array(np.repeat(rgba[..., 3:], 3, axis=-1), "latlong")
    return rgb.rotated(to_object), alpha.rotated(to_object)


def _object_light(light: np.ndarray | ObjectLight) -> ObjectLight:
    return light if isinstance(light, ObjectLight) else ObjectLight(np.asarray(light))


def shade_display(
    mesh: pv.PolyData, light: np.ndarray | ObjectLight, state: DisplayState
) -> np.ndarray:
    """Linear radiance (N, 3) a display mode shows (``ao``: the AO grey).

    ``light``: object-frame SH coefficients (n^2, 3) or an :class:`ObjectLight`. ``state``
    is resolved for this mesh first (``"auto"`` AO exponent, lmax capped at the bake's);
    the formulas are those of :mod:`shvis.shading.display`; a :class:`Mirror` then blends the
    picture modes with the reflected environment by Fresnel.
    """
    lit = _object_light(light)
    lights, visibility, local = lit.lights, lit.visibility, lit.local
    baked = BakedMesh.from_polydata(mesh)
    state = state.resolved(baked.mode, baked.lmax)
    light = check_coeffs(lit.sh)
    n = (state.lmax + 1) ** 2
    if light.shape[0] < n:
        raise ValueError(f"light has {light.shape[0]} coefficients, lmax {state.lmax} needs {n}")
    parsed = state.parsed
    ao = np.clip(np.asarray(baked.ao, dtype=np.float64), 0.0, None)
    if parsed.kind == "ao":
        return np.repeat(ao[:, None], 3, axis=1)
    local_sh = light[:n] * coefficient_mask(parsed, state.lmax)[:, None]
    if parsed.kind == "bent":
        transfer = bent_transfer(baked.bent_normal, state.lmax)
    else:
        transfer = baked.transfer[:, :n].astype(np.float64)
    radiance = transfer @ local_sh
    for lamp_light in local if parsed.shader_kind == "transfer" else ():
        lamp = lamp_light.sh[:n] * coefficient_mask(parsed, state.lmax)[:, None]
        radiance = radiance + (transfer @ lamp) * lamp_light.weights[:, None]
    k = state.ao_factor_exponent()
    if k:
        radiance *= ao[:, None] ** k
    if lights and parsed.with_lights:
        if visibility is None or np.shape(visibility) != (mesh.n_points, len(lights), 3):
            raise ValueError(
                f"visibility must be ({mesh.n_points}, {len(lights)}, 3) for the lights"
            )
        radiance = radiance + light_irradiance(lights, visibility) / np.pi
    exitant = state.sh_scale * radiance * np.asarray(state.albedo)
    if lit.mirror is not None and not parsed.signed:
        exitant = _mirrored(mesh, exitant, lit.mirror)
    return exitant


def _fresnel(mesh: pv.PolyData, mirror: Mirror) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``F`` (N,) at each vertex for the eye, the unit directions to it and the normals."""
    points = np.asarray(mesh.points, dtype=np.float64)
    normals = np.asarray(mesh.point_data["Normals"], dtype=np.float64)
    to_eye = mirror.eye[None, :] - points
    to_eye /= np.linalg.norm(to_eye, axis=1, keepdims=True)
    f0, specular = mirror.materials[:, 0], mirror.materials[:, 1]
    return specular * schlick(f0, np.einsum("ij,ij->i", normals, to_eye)), to_eye, normals


def display_opacity(light: np.ndarray | ObjectLight, mesh: pv.PolyData, state: DisplayState):
    """Per-vertex opacity (N,) of the picture: ``1 - (1 - F) t`` on glass parts, else 1.

    Only picture modes show glass (as the shader: not ``ao``, not the signed views).
    """
    lit = _object_light(light)
    parsed = state.parsed
    if lit.mirror is None or parsed.kind == "ao" or parsed.signed:
        return np.ones(mesh.n_points)
    fresnel = _fresnel(mesh, lit.mirror)[0]
    return glass_opacity(fresnel, lit.mirror.materials[:, 2])


def _mirrored(mesh: pv.PolyData, diffuse: np.ndarray, mirror: Mirror) -> np.ndarray:
    """``(F L_env(r) + (1 - F)(1 - t) diffuse) / alpha`` per vertex.

    ``t`` = 0: ``(1 - F) diffuse + F L_env(r)`` (:mod:`shvis.lighting.reflection`).
    """
    fresnel, to_eye, normals = _fresnel(mesh, mirror)
    transmission = mirror.materials[:, 2]
    mirrored = reflect(to_eye, normals)
    seen = mirror.env.radiance(mirrored)
    if mirror.near is not None:  # neighbours over the far map: premultiplied "over"
        rgb, alpha = mirror.near
        seen = seen * (1.0 - alpha.radiance(mirrored)) + rgb.radiance(mirrored)
    kept = ((1.0 - fresnel) * (1.0 - transmission))[:, None] * diffuse + fresnel[:, None] * seen
    return kept / np.maximum(glass_opacity(fresnel, transmission), 1e-4)[:, None]


def model_irradiance(
    mesh: pv.PolyData, light: np.ndarray | ObjectLight, state: DisplayState
) -> np.ndarray:
    """Irradiance (N, 3) of the ``sh_ao`` model: ``pi x`` its radiance at albedo 1, scale 1."""
    plain = state.replace(mode="sh_ao", albedo=(1.0, 1.0, 1.0), sh_scale=1.0)
    return np.pi * shade_display(mesh, light, plain)


def negative_vertices(
    mesh: pv.PolyData, light: np.ndarray | ObjectLight, state: DisplayState
) -> np.ndarray:
    """Boolean (N,): where the ``sh_ao`` model's irradiance luminance is negative unclamped.

    The SH part rings below zero on the side facing away from a bright source
    (:mod:`shvis.lighting.ringing`); the display clamps it to black.
    """
    return model_irradiance(mesh, light, state) @ REC709 < 0


def ringing_colors(
    mesh: pv.PolyData, light: np.ndarray | ObjectLight, state: DisplayState
) -> np.ndarray:
    """The ``ringing`` view (N, 3) uint8: the ``sh_ao`` colours, negative vertices marked."""
    colors = display_colors(mesh, light, state.replace(mode="sh_ao"))
    colors[negative_vertices(mesh, light, state)] = RINGING_COLOR
    return colors


#: A signed view's scale reaches this percentile of its vertices' absolute values.
SIGNED_PERCENTILE = 99.0


def signed_scale_top(radiance: np.ndarray) -> float:
    """Top of a band or coefficient view's scale: the p99 of ``|luminance|`` (N, 3) values.

    The diverging map's ends stand for ``+-top`` (radiance in the map's units): the data's
    own range, symmetric so grey stays zero, whatever the exposure -- a metered exposure
    is made for the picture, whose values are far larger than one band's. About 1 % of
    the vertices clamp at the ends. 1 where every value is 0.
    """
    values = np.abs(np.asarray(radiance, dtype=np.float64) @ REC709)
    top = float(np.percentile(values, SIGNED_PERCENTILE)) if values.size else 0.0
    return top if top > 0 else 1.0


def signed_stops(top: float) -> float:
    """The stops at which :func:`~shvis.lighting.tonemap.diverging` maps ``+-top`` to its ends."""
    return -float(np.log2(top))


def display_colors(
    mesh: pv.PolyData, light: np.ndarray | ObjectLight, state: DisplayState
) -> np.ndarray:
    """8-bit sRGB (or gamma / response-encoded) colours (N, 3) of :func:`shade_display`.

    The ``ao`` mode shows AO directly as the display value; band and coefficient views
    (signed) go through the diverging map at their own scale (:func:`signed_scale_top`,
    not the exposure); every other mode through the tonemap of ``state``.
    """
    radiance = shade_display(mesh, light, state)
    if state.parsed.kind == "ao":
        return to_uint8(radiance)
    if state.parsed.signed:
        return to_uint8(diverging(radiance, signed_stops(signed_scale_top(radiance))))
    return to_uint8(tonemap(radiance, state.exposure, state.operator, state.gamma, state.response))
