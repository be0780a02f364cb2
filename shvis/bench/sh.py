"""``shvis bench sh``: basis, rotation and projection -- speed, accuracy and failure charts.

Writes ``sh.json`` and the charts ``sh_basis.png``, ``sh_rotation.png``,
``sh_projection.png`` and ``sh_failures.png`` into the output folder.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import scipy.special

from shvis.bench.common import best_time, new_figure, save_figure, write_json
from shvis.sh import eval_basis, gauss_legendre, project, rotate, rotation_blocks
from shvis.sh.basis import _sphericart, eval_basis_factorial
from shvis.sh.conventions import band_and_order, index, n_coeffs
from shvis.sh.euler import (
    axis_rotation,
    rotation_blocks_from_euler_angles,
    rotation_blocks_quadrature,
)
from shvis.sh.sampling import SPHERE_SCHEMES, random_rotation, sample_sphere


def _dirs(n: int, seed: int = 0) -> np.ndarray:
    d = np.random.default_rng(seed).normal(size=(n, 3))
    return d / np.linalg.norm(d, axis=1)[:, None]


def _scipy_basis(dirs: np.ndarray, lmax: int) -> np.ndarray:
    """Real SH through scipy's complex ``sph_harm_y`` (the slow textbook path)."""
    theta = np.arccos(dirs[:, 2])
    phi = np.mod(np.arctan2(dirs[:, 1], dirs[:, 0]), 2 * np.pi)
    out = np.empty((len(dirs), n_coeffs(lmax)))
    for l in range(lmax + 1):
        for m in range(l + 1):
            y = scipy.special.sph_harm_y(l, m, theta, phi)
            out[:, index(l, m)] = y.real if m == 0 else np.sqrt(2) * y.real
            if m:
                out[:, index(l, -m)] = np.sqrt(2) * y.imag
    return out


def basis_times(lmax: int, n: int, repeat: int) -> dict[str, float]:
    """Seconds for ``n`` directions: the recurrence, the auto engine and raw sphericart."""
    d = _dirs(n)
    sc = _sphericart(lmax)
    return {
        "recurrence": best_time(lambda: eval_basis(d, lmax, engine="recurrence"), repeat),
        "auto": best_time(lambda: eval_basis(d, lmax), repeat),
        "sphericart_raw": best_time(lambda: sc.compute(d), repeat),
    }


def _basis_times_single_thread(lmax: int, n: int, repeat: int) -> dict[str, float]:
    """Run :func:`basis_times` in a child process with one OpenMP thread.

    sphericart reads ``OMP_NUM_THREADS`` once; changing it in-process is unsafe.
    """
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    code = (
        "import json,sys; from shvis.bench.sh import basis_times; "
        f"print(json.dumps(basis_times({lmax}, {n}, {repeat})))"
    )
    res = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    return json.loads(res.stdout.strip().splitlines()[-1])


def bench_basis(quick: bool) -> dict:
    """Basis time vs lmax for every engine, plus the 1M-direction goal at lmax 4 and 8."""
    n_big = 200_000 if quick else 1_000_000
    repeat = 2 if quick else 5
    goal = {}
    for lmax in (4, 8):
        goal[str(lmax)] = {
            "all_threads": basis_times(lmax, n_big, repeat),
            "one_thread": _basis_times_single_thread(lmax, n_big, repeat),
        }
    lmaxes = [1, 2, 4, 8, 16] if quick else [1, 2, 4, 8, 16, 32, 64]
    n_curve, n_scipy = (20_000, 500) if quick else (100_000, 2000)
    curve = {
        "lmax": lmaxes,
        "n": n_curve,
        "recurrence": [],
        "auto": [],
        "sphericart_raw": [],
        "scipy_per_n": [],
    }
    for lmax in lmaxes:
        t = basis_times(lmax, n_curve, repeat)
        for key in ("recurrence", "auto", "sphericart_raw"):
            curve[key].append(t[key])
        d = _dirs(n_scipy)
        curve["scipy_per_n"].append(best_time(lambda: _scipy_basis(d, lmax), 1) * n_curve / n_scipy)
    return {"n_directions": n_big, "goal": goal, "curve": curve}


def bench_rotation(quick: bool) -> dict:
    """Rotation-block build time vs lmax: Ivanic-Ruedenberg vs the Euler reference."""
    R = random_rotation(1)
    lmaxes = list(range(1, 11 if quick else 21))
    number = 20 if quick else 200
    out = {"lmax": lmaxes, "ivanic_ruedenberg": [], "euler_reference": [], "rotate_rgb": []}
    for lmax in lmaxes:
        out["ivanic_ruedenberg"].append(best_time(lambda: rotation_blocks(R, lmax), 5, number))
        out["euler_reference"].append(
            best_time(lambda: rotation_blocks_from_euler_angles(R, lmax), 5, number)
        )
        c = np.ones((n_coeffs(lmax), 3))
        blocks = rotation_blocks(R, lmax)
        out["rotate_rgb"].append(best_time(lambda: rotate(c, R, blocks), 5, number))
    return out


def _test_function(d: np.ndarray) -> np.ndarray:
    """Smooth, not band-limited: ``exp(2 w.a) (1 + 0.5 sin(3x))``."""
    a = np.array([0.3, 0.5, 0.81])
    return np.exp(2 * d @ (a / np.linalg.norm(a))) * (1 + 0.5 * np.sin(3 * d[:, 0]))


def bench_projection(quick: bool, lmax: int = 4) -> dict:
    """Projection error vs time for every sampling scheme at several N."""
    ref_dirs, ref_w = gauss_legendre(80)
    ref = project(_test_function(ref_dirs), ref_dirs, ref_w, lmax)
    ns = [64, 256, 1024, 4096, 16384] if quick else [64, 256, 1024, 4096, 16384, 65536, 262144]
    seeds = 2 if quick else 5
    out = {"lmax": lmax, "n": ns, "schemes": {}}
    for scheme in SPHERE_SCHEMES:
        rows = []
        for n in ns:
            errs, counts = [], []
            for seed in range(seeds):
                dirs, w = sample_sphere(
                    scheme, n, seed=seed if scheme != "gauss_legendre" else None
                )
                c = project(_test_function(dirs), dirs, w, lmax)
                errs.append(np.linalg.norm(c - ref) / np.linalg.norm(ref))
                counts.append(len(dirs))
            dirs, w = sample_sphere(scheme, n, seed=0 if scheme != "gauss_legendre" else None)
            seconds = best_time(lambda: project(_test_function(dirs), dirs, w, lmax), 3)
            rows.append(
                {
                    "n": int(np.mean(counts)),
                    "rel_error": float(np.sqrt(np.mean(np.square(errs)))),
                    "seconds": seconds,
                }
            )
        out["schemes"][scheme] = rows
    return out


def bench_failures(quick: bool) -> dict:
    """Where methods fail: factorial Legendre, float32, sphericart's range, Euler angles."""
    lmax = 100
    d = _dirs(200, seed=5)
    ref = eval_basis(d, lmax, engine="recurrence")
    band, _ = band_and_order(ref.shape[1])
    with np.errstate(all="ignore"):
        per_band = {
            "factorial_thesis": np.abs(eval_basis_factorial(d, lmax) - ref),
            "float32": np.abs(eval_basis(d, lmax, np.float32, engine="recurrence") - ref),
            "sphericart": np.abs(eval_basis(d, lmax, engine="sphericart") - ref),
        }
    bands = {}
    for key, err in per_band.items():
        err = np.where(np.isfinite(err), err, np.inf)
        bands[key] = [float(err[:, band == l].max()) for l in range(lmax + 1)]
    betas = np.logspace(-10, np.log10(np.pi / 2), 5 if quick else 12)
    rng = np.random.default_rng(0)
    euler_err, ir_err = [], []
    for beta in betas:
        exact = axis_rotation("z", 0.9) @ axis_rotation("y", beta) @ axis_rotation("z", -0.4)
        u, _, vt = np.linalg.svd(exact + rng.normal(scale=1e-13, size=(3, 3)))
        R = u @ vt
        truth = rotation_blocks_quadrature(R, 6)
        euler_err.append(
            max(
                np.abs(a - b).max()
                for a, b in zip(rotation_blocks_from_euler_angles(R, 6), truth, strict=True)
            )
        )
        ir_err.append(
            max(np.abs(a - b).max() for a, b in zip(rotation_blocks(R, 6), truth, strict=True))
        )
    return {
        "bands": bands,
        "beta": betas.tolist(),
        "euler_error": euler_err,
        "ivanic_ruedenberg_error": ir_err,
        "rotation_noise": 1e-13,
    }


def _charts(results: dict, out_dir: Path) -> list[Path]:
    paths = []
    basis = results["basis"]["curve"]
    fig, (ax,) = new_figure()
    for key, label in (
        ("recurrence", "shvis recurrence (numpy, 1 thread)"),
        ("auto", "shvis auto (sphericart + sign adapter)"),
        ("sphericart_raw", "sphericart raw"),
        ("scipy_per_n", "scipy sph_harm_y"),
    ):
        ax.loglog(basis["lmax"], np.array(basis[key]) * 1e3, "o-", label=label)
    ax.set(xlabel="lmax", ylabel=f"ms for {basis['n']:,} directions", title="basis evaluation")
    ax.legend(fontsize=8)
    paths.append(save_figure(fig, out_dir / "sh_basis.png"))

    rot = results["rotation"]
    fig, (ax,) = new_figure()
    ax.semilogy(
        rot["lmax"],
        np.array(rot["ivanic_ruedenberg"]) * 1e3,
        "o-",
        label="Ivanic-Ruedenberg blocks",
    )
    ax.semilogy(
        rot["lmax"],
        np.array(rot["euler_reference"]) * 1e3,
        "s-",
        label="ZYZ Euler (zxzxz) reference",
    )
    ax.semilogy(rot["lmax"], np.array(rot["rotate_rgb"]) * 1e3, "^-", label="apply blocks (RGB)")
    ax.axhline(0.2, color="grey", ls=":", label="goal 0.2 ms @ l=4")
    ax.axhline(5.0, color="grey", ls="--", label="goal 5 ms @ l=10")
    ax.set(xlabel="lmax", ylabel="ms per rotation", title="SH rotation per frame")
    ax.legend(fontsize=8)
    paths.append(save_figure(fig, out_dir / "sh_rotation.png"))

    proj = results["projection"]
    fig, axes = new_figure(2)
    for scheme, rows in proj["schemes"].items():
        n = [r["n"] for r in rows]
        err = [max(r["rel_error"], 1e-17) for r in rows]
        axes[0].loglog(n, err, "o-", label=scheme)
        axes[1].loglog([r["seconds"] * 1e3 for r in rows], err, "o-", label=scheme)
    n = np.array(proj["n"], dtype=float)
    axes[0].loglog(n, 0.5 * n**-0.5, "k:", label="N^-1/2")
    axes[0].set(
        xlabel="samples N",
        ylabel="relative coefficient error",
        title=f"projection accuracy, lmax {proj['lmax']}",
    )
    axes[1].set(
        xlabel="ms per projection", ylabel="relative coefficient error", title="speed vs accuracy"
    )
    axes[0].legend(fontsize=8)
    paths.append(save_figure(fig, out_dir / "sh_projection.png"))

    fail = results["failures"]
    fig, axes = new_figure(2)
    for key, label in (
        ("factorial_thesis", "thesis eq. 1.14 (float factorials)"),
        ("float32", "float32 recurrence"),
        ("sphericart", "sphericart 2.0.4"),
    ):
        vals = np.array(fail["bands"][key])
        axes[0].semilogy(np.arange(len(vals)), np.where(np.isfinite(vals), vals, 1e3), label=label)
    axes[0].set(
        xlabel="band l",
        ylabel="max |error| vs float64 recurrence (inf drawn as 1e3)",
        title="basis evaluation breaks",
        ylim=(1e-17, 1e4),
    )
    axes[0].legend(fontsize=8)
    axes[1].loglog(fail["beta"], fail["euler_error"], "o-", label="textbook ZYZ angles")
    axes[1].loglog(
        fail["beta"],
        np.maximum(fail["ivanic_ruedenberg_error"], 1e-17),
        "s-",
        label="Ivanic-Ruedenberg",
    )
    axes[1].set(
        xlabel="beta (rad)", ylabel="max block error, lmax 6", title="gimbal lock, R noise 1e-13"
    )
    axes[1].legend(fontsize=8)
    paths.append(save_figure(fig, out_dir / "sh_failures.png"))
    return paths


def run(out_dir: Path, quick: bool = False) -> list[Path]:
    """Run the suite; returns the files written."""
    out_dir = Path(out_dir)
    results = {
        "basis": bench_basis(quick),
        "rotation": bench_rotation(quick),
        "projection": bench_projection(quick),
        "failures": bench_failures(quick),
        "quick": quick,
    }
    goal = results["basis"]["goal"]
    rot = results["rotation"]
    results["summary"] = {
        "basis_ratio_one_thread_recurrence_vs_sphericart": {
            k: v["one_thread"]["recurrence"] / v["one_thread"]["sphericart_raw"]
            for k, v in goal.items()
        },
        "basis_ratio_auto_vs_sphericart_same_threads": {
            k: v["all_threads"]["auto"] / v["all_threads"]["sphericart_raw"]
            for k, v in goal.items()
        },
        "rotation_blocks_ms": {
            str(l): rot["ivanic_ruedenberg"][rot["lmax"].index(l)] * 1e3
            for l in (4, 10)
            if l in rot["lmax"]
        },
    }
    written = [write_json(out_dir / "sh.json", results)]
    written += _charts(results, out_dir)
    return written
