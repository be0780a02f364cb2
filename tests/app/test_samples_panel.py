"""The Sample distribution panel first shows what the selected mesh's bake traced."""

from shvis.app.model import MeshEntry, SceneModel
from shvis.app.panels.samples import SamplesPanel
from shvis.bake import bake
from shvis.bake.baked import BakedMesh
from shvis.mesh import generate as G


def test_the_panel_follows_each_new_bake_and_then_the_user(qtbot, small_baked):
    model = SceneModel()
    model.add_mesh(MeshEntry("blob", small_baked))
    model.set_selected(0)
    panel = SamplesPanel(model)
    qtbot.addWidget(panel)
    baked = BakedMesh.from_polydata(small_baked).settings
    assert (panel.scheme.currentText(), panel.count.value()) == (baked.scheme, baked.rays)
    assert f"{baked.rays} {baked.scheme} rays" in panel.bake_label.text()
    panel.scheme.setCurrentText("uniform")  # the user explores another scheme
    panel.refresh()
    assert panel.scheme.currentText() == "uniform"
    other = bake(G.blob(500, seed=3), 2, "shadowed", 64, scheme="stratified")
    model.add_mesh(MeshEntry("other", other))
    model.set_selected(1)
    panel.flush()  # the redraw the model's event scheduled
    assert (panel.scheme.currentText(), panel.count.value()) == ("stratified", 64)
