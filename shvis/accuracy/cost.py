"""What a light model costs, counted: rays, vertex slots per frame, shadow rays per turn.

:func:`shvis.accuracy.plan.plan` chooses between models by cost, so the cost must be the
same for the same inputs whatever the machine is doing: it is *counted work* times fixed
per-unit costs, never a timing taken while the plan runs. The units were measured once on
the project's reference machine (2-core AMD EPYC, Mesa llvmpipe) by the benchmarks named
beside each constant, and are fixed here; on another machine every candidate's cost scales
alike, so the choice stays the same.

A candidate with ``rays`` hemisphere rays per vertex, SH band limit ``lmax`` and lights
needing ``shadow_rays`` rays per vertex (the sum of
:func:`~shvis.lighting.lights.shadow_ray_count` over its lights), on a mesh of ``N``
vertices and ``F`` faces, costs (seconds)

* bake: ``F SECONDS_PER_FACE + N rays SECONDS_PER_RAY + N shadow_rays SECONDS_PER_SHADOW_RAY``;
* frame: ``N (SECONDS_PER_VERTEX + slots SECONDS_PER_SLOT)``, ``slots = (lmax+1)^2 + 4``
  (transfer, AO, bent normal) ``+ 3`` with lights (their RGB direct term) -- what the
  renderer spends per vertex, from ``shvis bench render``;
* turn (the light turned in the object frame): ``N (SECONDS_PER_TURN_VERTEX + shadow_rays
  SECONDS_PER_SHADOW_RAY)`` with lights -- the estimate the turn shows at once and uploads
  (:mod:`shvis.bake.progressive_shadows`, on the UI thread), then the lights' visibility
  traced again in the background: off the UI thread, but every ray still traced, so
  counted as before; pure SH turns for free (a rotation of ``L``);

and in all ``bake + FRAMES frame + TURNS turn`` (:func:`model_cost`).
"""

from __future__ import annotations

from dataclasses import dataclass

from shvis.sh import n_coeffs

#: Seconds per hemisphere ray of a bake: 1 / 11.96 Mrays/s (``shvis bench bake``, 199,811
#: vertices x 256 rays on 2 threads, bake.json ``rates``).
SECONDS_PER_RAY = 1.0 / 11.96e6
#: Seconds per shadow ray: robust mode, 1.18x a bake's ray (``shvis bench bake``: 4.37 s
#: robust against 3.69 s fast on the same rays).
SECONDS_PER_SHADOW_RAY = 1.18 * SECONDS_PER_RAY
#: Seconds per face of building the Embree scene (about 0.5 s for 400k faces).
SECONDS_PER_FACE = 1.25e-6
#: Per-frame seconds per vertex, whatever the model (rasterisation, tonemap): 57.9 ms at
#: 199,811 vertices (``shvis bench render``, render.json, the intercept of the fit below).
SECONDS_PER_VERTEX = 2.9e-7
#: Per-frame seconds per vertex and float slot: 0.4165 ms per slot at 199,811 vertices
#: (render.json ``lmax_slope_200k``: sh_l2, sh_l4, sh_l6 at 63.3, 67.8, 80.0 ms).
SECONDS_PER_SLOT = 2.08e-9
#: Seconds per vertex of a turn's shown estimate with lights (the estimate, the direct
#: term and its upload, on the UI thread): about 24 ms at 199,811 vertices with one light
#: and nothing tracing beside it (``shvis bench turn``'s parts, a loaded machine).
SECONDS_PER_TURN_VERTEX = 1.2e-7
#: Frames a model is shown for (30 s at 30 fps).
FRAMES = 900
#: Times the light is turned in the object frame while it is shown.
TURNS = 30
#: Vertex slots besides the transfer: AO and the bent normal.
BASE_SLOTS = 4
#: Slots of the lights' direct term (R, G, B) when there are lights.
DIRECT_SLOTS = 3


@dataclass(frozen=True)
class Cost:
    """A model's counted cost in seconds: its bake, one frame, one turn of the light."""

    bake: float
    frame: float
    turn: float

    @property
    def total(self) -> float:
        """``bake + FRAMES frame + TURNS turn``."""
        return self.bake + FRAMES * self.frame + TURNS * self.turn


def model_cost(n_vertices: int, n_faces: int, lmax: int, rays: int, shadow_rays: int = 0) -> Cost:
    """The :class:`Cost` of a model (module docstring): counted work times the units."""
    slots = n_coeffs(lmax) + BASE_SLOTS + (DIRECT_SLOTS if shadow_rays else 0)
    shadows = n_vertices * shadow_rays * SECONDS_PER_SHADOW_RAY
    return Cost(
        bake=n_faces * SECONDS_PER_FACE + n_vertices * rays * SECONDS_PER_RAY + shadows,
        frame=n_vertices * (SECONDS_PER_VERTEX + slots * SECONDS_PER_SLOT),
        turn=shadows + (n_vertices * SECONDS_PER_TURN_VERTEX if shadow_rays else 0.0),
    )
