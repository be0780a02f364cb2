"""The error view's "below the reference's noise" vertices: own colour, legend, summary."""

import numpy as np

from shvis.accuracy.error import BELOW_NOISE_COLOR, BELOW_NOISE_LABEL
from shvis.accuracy.reference import ReferenceIrradiance
from shvis.lighting import synthetic
from shvis.render.legend import Legend
from shvis.render.scene import error_summary, set_view
from shvis.render.sh_actor import add_sh_mesh
from tests.render.conftest import shot


def test_vertices_below_the_noise_are_drawn_labelled_and_counted(plotter, baked_blobs):
    """A reference equal to the model plus 5 % on the upper half of the vertices (x > 0)
    with a stderr of 10 % on the lower half: the lower half is below the noise (|d| = 0 <=
    2 s), the upper half is not (s = 0). The CPU picture gives exactly the lower half the
    teal, the render shows teal pixels, the legend labels the swatch, the line says 50 %."""
    baked = baked_blobs[2]
    env = synthetic.sun_sky().to_environment(128)
    ctrl = add_sh_mesh(plotter, baked, env.project(2))
    exact = ctrl.model_irradiance()
    upper = np.asarray(baked.points)[:, 0] > 0
    irradiance = exact * np.where(upper, 1.05, 1.0)[:, None]
    stderr = np.where(upper, 0.0, 0.1)[:, None] * exact
    ref = ReferenceIrradiance(np.arange(baked.n_points), irradiance, stderr, rays=64)
    ctrl.update(state=ctrl.state.replace(mode="error"), reference=ref)
    np.testing.assert_array_equal(ctrl.below_noise(), ~upper)
    teal = np.round(255 * np.asarray(BELOW_NOISE_COLOR)).astype(np.uint8)
    picture = np.asarray(ctrl._cpu._mesh.point_data["shvis_rgb"])  # what VTK draws
    np.testing.assert_array_equal(np.all(picture == teal, axis=1), ~upper)
    set_view(plotter, baked, "+z")
    image = shot(plotter)[..., :3].astype(int)
    near_teal = np.all(np.abs(image - teal) <= 2, axis=-1)
    assert near_teal.mean() > 0.02  # the lower half shows in its colour
    legend = Legend(plotter)
    legend.show(ctrl.shown, ctrl.error_top)
    assert legend.nan_label == BELOW_NOISE_LABEL == "below the reference's noise"
    assert (
        legend.actor.GetDrawNanAnnotation() and legend.actor.GetNanAnnotation() == BELOW_NOISE_LABEL
    )
    line = error_summary(ctrl)
    share = f"{(~upper).mean():.1%} of vertices below the reference's noise"
    assert share in line, line
