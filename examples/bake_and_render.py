"""Bake a generated mesh and render it offscreen under the built-in sky, GPU and CPU.

Run: ``.venv/bin/python examples/bake_and_render.py [OUT_FOLDER]`` (default: out/example).
Writes ``sh.png`` (the GLSL path) and ``cpu.png`` (``shvis.shading.shade`` as vertex colours)
and prints how far apart they are.
"""

import sys
from pathlib import Path

import numpy as np

from shvis.bake import bake
from shvis.lighting import synthetic
from shvis.mesh import generate
from shvis.render.scene import build_scene, save_screenshot

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("out/example")
mesh = generate.blob(20_000, seed=7)
baked = bake(mesh, lmax=4, mode="shadowed", rays=128)
print(f"{baked.n_points} vertices baked; mean AO {float(baked['ao'].mean()):.3f}")
env = synthetic.sun_sky().to_environment(512)
scene = build_scene(baked, env, lmax=4, exposure=-3.5, size=(480, 360), view="+z")
gpu = save_screenshot(scene.plotter, out / "sh.png")
scene.mesh.set_display(mode="cpu_reference")
cpu = save_screenshot(scene.plotter, out / "cpu.png")
scene.plotter.close()

from PIL import Image  # noqa: E402

a, b = (np.asarray(Image.open(p), int) for p in (gpu, cpu))
print(f"wrote {gpu} and {cpu}; mean |GPU - CPU| = {np.abs(a - b).mean():.3f} grey levels")
