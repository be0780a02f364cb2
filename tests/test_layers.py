"""Layering: lower layers never import Qt, and the headless ones not VTK either.

napari's rule, checked in a fresh interpreter per module so nothing else has imported them.
"""

import subprocess
import sys

import pytest

NO_VTK = [
    "shvis.sh",
    "shvis.sh.euler",
    "shvis.sh.windowing",
    "shvis.bench.sh",
    "shvis.lighting",
    "shvis.lighting.bands",
    "shvis.lighting.report",
    "shvis.bench.env",
]
GUI = ("PyQt5", "pyvistaqt")
GL_AND_VTK = ("vtkmodules", "pyvista")


def imported(module):
    code = f"import sys, {module}; print(' '.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(out.stdout.split())


@pytest.mark.parametrize("module", NO_VTK)
def test_headless_modules_import_no_gui_and_no_vtk(module):
    mods = imported(module)
    assert not [m for m in (*GUI, *GL_AND_VTK) if m in mods]


@pytest.mark.parametrize(
    "module",
    [
        "shvis.mesh",
        "shvis.mesh.generate",
        "shvis.bake",
        "shvis.shading",
        "shvis.shading.shade",
        "shvis.shading.display",
        "shvis.accuracy",
        "shvis.export",
        "shvis.export.gltf",
        "shvis.bench.bake",
        "shvis.app.model",
        "shvis.app.session",
        "shvis.app.undo",
    ],
)
def test_bake_layer_and_the_model_touch_no_opengl_and_no_qt(module):
    mods = imported(module)
    assert not [m for m in mods if m.startswith(GUI) or "Rendering" in m or "OpenGL" in m]


@pytest.mark.parametrize("module", ["shvis.render.scene", "shvis.render.offscreen", "shvis.cli"])
def test_importing_sets_no_environment_variables(module):
    # threadpoolctl >= 3.6 sets KMP_DUPLICATE_LIB_OK itself when imported: its business, not
    # shvis', so it is imported before the snapshot
    code = (
        "import os, threadpoolctl; before = dict(os.environ); "
        f"import {module}; print(dict(os.environ) == before)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"


def test_the_public_names_resolve_at_the_top_and_cost_nothing_until_used():
    code = (
        "import sys, shvis; assert 'pyvista' not in sys.modules; "
        "from shvis.accuracy.plan import Plan, plan; from shvis.mesh.io import load_mesh; "
        "assert shvis.plan is plan and shvis.Plan is Plan and shvis.load_mesh is load_mesh; "
        "print('ok')"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ok"
