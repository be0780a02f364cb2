"""The ``shvis`` command end to end, in subprocesses (real argument parsing, real exit codes)."""

import argparse
import json
import subprocess
import sys

import numpy as np
from PIL import Image


def run_shvis(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "shvis.cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )


def test_demo_lobes_picture(tmp_path):
    out = tmp_path / "lobes.png"
    res = run_shvis("demo", "--lobes", str(out))
    assert res.returncode == 0, res.stderr
    assert str(out) in res.stdout
    img = np.asarray(Image.open(out).convert("RGB")).astype(int)
    green = (img[..., 1] > img[..., 0] + 40) & (img[..., 1] > img[..., 2] + 40)
    red = (img[..., 0] > img[..., 1] + 40) & (img[..., 0] > img[..., 2] + 40)
    assert green.mean() > 0.02 and red.mean() > 0.02  # both signs drawn


def test_bench_sh_quick_writes_json_and_charts(tmp_path):
    res = run_shvis("bench", "sh", "--quick", "--out-dir", str(tmp_path))
    assert res.returncode == 0, res.stderr
    data = json.loads((tmp_path / "sh.json").read_text())
    assert set(data["summary"]) >= {
        "rotation_blocks_ms",
        "basis_ratio_auto_vs_sphericart_same_threads",
    }
    for name in ("sh_basis", "sh_rotation", "sh_projection", "sh_failures"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000


def test_bad_lmax_is_a_clear_error(tmp_path):
    res = run_shvis("demo", "--lmax", "-3", "--lobes", str(tmp_path / "x.png"))
    assert res.returncode == 2
    assert "lmax must be in" in res.stderr
    assert not (tmp_path / "x.png").exists()


def test_warnings_are_one_line_each(tmp_path):
    import pyvista as pv

    s = pv.Sphere(theta_resolution=16, phi_resolution=16).clean().triangulate()
    f = s.regular_faces[:, [0, 2, 1]]  # wound inside out
    pv.PolyData(s.points, np.hstack([np.full((len(f), 1), 3), f]).ravel()).save(
        tmp_path / "inside_out.ply"
    )
    res = run_shvis(
        "bake", str(tmp_path / "inside_out.ply"), "-o", str(tmp_path / "b.vtp"), "--rays", "16"
    )
    assert res.returncode == 0, res.stderr
    lines = [x for x in res.stderr.splitlines() if x.strip()]
    said = [x for x in lines if x.startswith("shvis: warning: ")]
    assert len(said) == 1 and "turned 1 of 1 closed shells right side out" in said[0]
    assert not [x for x in lines if "load_mesh(" in x]  # no Python source lines
    assert "AO mean 1.000" in res.stdout  # baked right side out: nothing occludes a sphere


def test_bench_hybrid_quick_beats_pure_sh_under_a_sun(tmp_path):
    """Against the every-texel reference (Embree visibility per texel): the sun's shadow."""
    res = run_shvis("bench", "hybrid", "--quick", "--out-dir", str(tmp_path))
    assert res.returncode == 0, res.stderr
    data = json.loads((tmp_path / "hybrid.json").read_text())
    assert len(data["lights"]) == 1 and (tmp_path / "hybrid_error.png").stat().st_size > 0
    for row in data["bakes"]:
        assert row["hybrid"]["mean"] < 0.25 * row["pure_sh"]["mean"]
        assert row["hybrid"]["mean"] < 0.01


def test_view_choices_are_the_render_views():
    # cli spells the names out so that `shvis --help` does not load VTK's OpenGL modules
    from shvis.cli import VIEW_CHOICES
    from shvis.render.scene import VIEWS

    assert VIEW_CHOICES == tuple(VIEWS)


def test_render_shows_a_bake_at_its_own_lmax(tmp_path):
    """A bake made at lmax 2 renders without --lmax as it does with --lmax 2; 4 is refused."""
    from shvis.mesh import generate as G

    mesh = tmp_path / "blob.ply"
    G.blob(1500, seed=3).save(mesh)
    baked = tmp_path / "blob.baked.vtp"
    res = run_shvis("bake", str(mesh), "-o", str(baked), "--lmax", "2", "--rays", "32")
    assert res.returncode == 0, res.stderr
    pictures = {}
    for name, extra in (("own", ()), ("two", ("--lmax", "2"))):
        out = tmp_path / f"{name}.png"
        res = run_shvis("render", str(baked), "-o", str(out), "--size", "160x120", *extra)
        assert res.returncode == 0, res.stderr
        pictures[name] = np.asarray(Image.open(out), int)
    assert np.array_equal(pictures["own"], pictures["two"])
    res = run_shvis("render", str(baked), "-o", str(tmp_path / "four.png"), "--lmax", "4")
    assert res.returncode == 2
    assert "holds lmax 2, not 4" in res.stderr and str(baked) in res.stderr
    assert not (tmp_path / "four.png").exists()


def test_every_command_prints_its_help():
    """``shvis COMMAND --help`` for every command: a help text with a stray ``%`` (argparse
    formats them) raised instead of printing (``shvis plan --help`` once did)."""
    from shvis.cli import build_parser

    parser = build_parser()
    (commands,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    assert len(commands.choices) >= 9
    for name, sub in commands.choices.items():
        text = sub.format_help()
        assert f"usage: shvis {name}" in text, name
    plan_help = " ".join(commands.choices["plan"].format_help().split())
    assert "floored at 5% of the mean" in plan_help
