"""Project the built-in sun-and-sky environment onto SH and report what the scene needs.

Run: ``.venv/bin/python examples/project_environment.py``
"""

import numpy as np

from shvis.lighting import synthetic
from shvis.lighting.bands import band_spectrum, choose_lmax
from shvis.lighting.irradiance import irradiance_from_sh, irradiance_reference

env = synthetic.sun_sky().to_environment(1024)
light = env.project(4)
print("L_00 (RGB):", np.round(light[0], 3))
print("energy per band:", np.round(band_spectrum(light).per_band, 2))
up = np.array([[0.0, 1.0, 0.0]])
print("irradiance at +Y, SH l=4:", irradiance_from_sh(light, up)[0])
print("irradiance at +Y, brute force:", irradiance_reference(env, up)[0])
choice = choose_lmax(env, purpose="irradiance", tol=0.01)
print(
    f"irradiance within 1 %: lmax {choice.lmax} (mean {choice.mean_error:.2%}, "
    f"max {choice.max_error:.2%})"
)
