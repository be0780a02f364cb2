"""``shvis bench keyframes``: interpolation error against keyframe spacing, and PCA size.

The generated hinged box (:func:`shvis.bake.keyframes.hinged_box`), its lid swinging over
0-90 degrees, lit by the built-in sun sky. For each keyframe spacing the lid is baked at the
keyframes; at test angles between them the interpolated bake
(:meth:`~shvis.bake.keyframes.KeyframeBake.at`) is compared with a bake *at the exact
angle* (same rays: the seed fixes them, so ray noise cancels and what is left is the
interpolation): error = mean over vertices of ``|E - E_exact|`` (mean over RGB) / mean
``E_exact``, ``E = pi T . L`` at lmax 4. The thesis guessed 5 degree spacing without
measuring it. Then the 5-degree keyframe set is compressed by PCA
(:func:`~shvis.bake.keyframes.compress`) with k components: error against the full set
and the numbers stored.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from shvis.bake import bake
from shvis.bake.baked import BakedMesh
from shvis.bake.keyframes import bake_keyframes, compress, hinged_box
from shvis.bench.common import new_figure, save_figure, write_json
from shvis.lighting import synthetic as S

SETTINGS = {"lmax": 4, "mode": "shadowed", "rays": 128, "seed": 0}
SPACINGS = (2.5, 5.0, 10.0, 15.0, 30.0, 45.0, 90.0)
RANGE = (0.0, 90.0)


def _error(estimate: np.ndarray, exact: np.ndarray) -> float:
    return float(np.abs(estimate - exact).mean(axis=1).mean() / max(exact.mean(), 1e-300))


def measure(quick: bool) -> dict:
    """Interpolation error per spacing and PCA error per component count."""
    mesh, hinge = hinged_box(resolution=10 if quick else 20)
    light = S.sun_sky().to_environment(256).project(SETTINGS["lmax"])
    spacings = (5.0, 15.0, 45.0) if quick else SPACINGS
    finest = bake_keyframes(
        mesh, 1, hinge, np.arange(RANGE[0], RANGE[1] + 1e-9, min(spacings) / 2), **SETTINGS
    )  # every keyframe and test angle of every spacing, baked once

    def irradiance(baked) -> np.ndarray:
        return np.pi * np.asarray(BakedMesh.from_polydata(baked).transfer, np.float64) @ light

    exact = {float(a): irradiance(finest.at(a)) for a in finest.angles}
    rows = []
    for spacing in spacings:
        keys = np.arange(RANGE[0], RANGE[1] + 1e-9, spacing)
        kb = finest.subset(keys)
        mids = keys[:-1] + spacing / 2
        errors = [_error(irradiance(kb.at(a)), exact[float(a)]) for a in mids]
        rows.append(
            {"spacing_deg": spacing, "keyframes": len(keys), "mean": float(np.mean(errors)),
             "max": float(np.max(errors))}
        )  # fmt: skip
    five = np.arange(RANGE[0], RANGE[1] + 1e-9, 5.0)
    kb5 = finest.subset(five)
    full = np.stack([irradiance_of(t, light) for t in kb5.transfer])
    pca = []
    for k in range(0, len(five), max(1, len(five) // 8)):
        c = compress(kb5, k)
        approx = np.stack([irradiance_of(t, light) for t in c.transfer()])
        err = float(np.mean([_error(a, b) for a, b in zip(approx, full, strict=True)]))
        pca.append(
            {"components": k, "mean": err, "floats": c.floats, "raw_floats": kb5.transfer.size}
        )
    check = bake(hinge.pose(mesh, 1, 45.0), **SETTINGS)
    stored = finest.subset([45.0]).transfer[0]
    same_rays = bool(np.array_equal(np.asarray(BakedMesh.from_polydata(check).transfer), stored))
    return {
        "vertices": mesh.n_points,
        "settings": SETTINGS,
        "range_deg": list(RANGE),
        "spacings": rows,
        "pca_5deg": pca,
        "keyframe_is_exact_bake": same_rays,
    }


def irradiance_of(transfer: np.ndarray, light: np.ndarray) -> np.ndarray:
    """``pi T . L`` (N, 3) of a transfer (N, n)."""
    return np.pi * np.asarray(transfer, np.float64) @ light


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite; returns the files written."""
    out_dir = Path(out_dir)
    results = measure(quick)
    results["quick"] = quick
    fig, (ax, bx) = new_figure(ncols=2, width=4.8)
    rows = results["spacings"]
    ax.loglog([r["spacing_deg"] for r in rows], [r["mean"] for r in rows], "o-", label="mean")
    ax.loglog([r["spacing_deg"] for r in rows], [r["max"] for r in rows], "s:", label="worst angle")
    ax.axvline(5.0, color="grey", ls="--", lw=1, label="thesis' 5 degrees")
    ax.set(xlabel="keyframe spacing (degrees)", ylabel="irradiance error at mid-angles",
           title="hinged lid: interpolation vs exact bake")  # fmt: skip
    ax.legend(fontsize=7)
    pca = results["pca_5deg"]
    bx.semilogy([p["components"] for p in pca], [max(p["mean"], 1e-9) for p in pca], "o-")
    bx.set(xlabel="PCA components (+ mean)", ylabel="irradiance error vs all keyframes",
           title=f"PCA of {len(pca) and pca[0]['raw_floats']:,} floats (5-degree set)")  # fmt: skip
    return [
        write_json(out_dir / "keyframes.json", results),
        save_figure(fig, out_dir / "keyframes.png"),
    ]
