"""The baked-mesh cache: atomic writes, invalidation, and the CLI around it."""

import subprocess
import sys

import numpy as np
import pytest

from shvis.bake import BakeSettings, bake, bake_cached, load_baked, save_baked
from shvis.bake.baked import settings_of
from shvis.bake.cache import cache_path
from shvis.bake.settings import ESTIMATORS
from shvis.cli import build_parser, main
from shvis.mesh import generate as G
from shvis.sh import n_coeffs
from shvis.shading.shade import LmaxWarning, shade


@pytest.fixture(scope="module")
def small():
    return G.blob(2000, seed=4)


def test_round_trip_keeps_data_and_settings(small, tmp_path):
    baked = bake(small, 3, "shadowed", 32, seed=5)
    save_baked(baked, tmp_path / "b.vtp")
    back = load_baked(tmp_path / "b.vtp")
    np.testing.assert_array_equal(back["sh_transfer"], baked["sh_transfer"])
    assert settings_of(back) == BakeSettings(lmax=3, mode="shadowed", rays=32, seed=5)


def test_cache_reuse_and_invalidation(small, tmp_path):
    path = tmp_path / "c.vtp"
    first, reused = bake_cached(small, path, lmax=2, rays=16)
    assert not reused
    again, reused = bake_cached(small, path, lmax=2, rays=16)
    assert reused
    np.testing.assert_array_equal(again["sh_transfer"], first["sh_transfer"])
    _, reused = bake_cached(small, path, lmax=2, rays=32)  # other settings
    assert not reused
    plain, reused = bake_cached(small, path, lmax=2, rays=32, estimator="plain")
    assert not reused and settings_of(plain).estimator == "plain"
    _, reused = bake_cached(small, path, lmax=2, rays=32, estimator="plain")
    assert reused
    changed = small.copy()
    changed.points[0] += 0.01  # a changed mesh
    _, reused = bake_cached(changed, path, lmax=2, rays=32)
    assert not reused


def test_the_cache_names_the_estimator():
    """Bakes differing only in the estimator get cache files of their own."""
    for estimator in ESTIMATORS:
        path = cache_path("m", "0" * 64, BakeSettings(estimator=estimator))
        assert path.name.endswith(f"-{estimator}.vtp")


def test_interrupted_bake_leaves_nothing(small, tmp_path):
    path = tmp_path / "never.vtp"

    def explode(done, total):
        raise RuntimeError("power cut")

    with pytest.raises(RuntimeError, match="power cut"):
        bake_cached(small, path, lmax=2, rays=16, progress=explode)
    assert list(tmp_path.iterdir()) == []


def test_interrupted_overwrite_keeps_the_old_file(small, tmp_path):
    path = tmp_path / "keep.vtp"
    bake_cached(small, path, lmax=2, rays=16)
    before = path.read_bytes()

    def explode(done, total):
        raise RuntimeError("power cut")

    with pytest.raises(RuntimeError):
        bake_cached(small, path, lmax=2, rays=64, progress=explode)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.vtp"]


@pytest.fixture
def fail_writes(monkeypatch):
    """Call it to make VTK's writer fail half-way: half the file on disk, then disk full."""
    import pyvista as pv

    real_save = pv.PolyData.save

    def half_then_fail(self, filename, *args, **kwargs):
        real_save(self, filename, *args, **kwargs)
        data = open(filename, "rb").read()
        open(filename, "wb").write(data[: len(data) // 2])
        raise OSError(28, "No space left on device", str(filename))

    return lambda: monkeypatch.setattr(pv.PolyData, "save", half_then_fail)


def test_a_write_that_fails_half_way_leaves_no_file(small, tmp_path, fail_writes):
    fail_writes()
    with pytest.raises(OSError, match="No space left"):
        bake_cached(small, tmp_path / "never.vtp", lmax=2, rays=16)
    assert list(tmp_path.iterdir()) == []  # neither the target nor the half-written temp


def test_a_write_that_fails_half_way_keeps_the_old_file(small, tmp_path, fail_writes, monkeypatch):
    path = tmp_path / "keep.vtp"
    bake_cached(small, path, lmax=2, rays=16)
    before = path.read_bytes()
    fail_writes()
    with pytest.raises(OSError):
        bake_cached(small, path, lmax=2, rays=64)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.vtp"]
    monkeypatch.undo()
    assert load_baked(path).field_data["bake_rays"][0] == 16  # still the old, whole bake


def test_lmax_0_bakes_round_trip_as_one_column(small, tmp_path):
    baked = bake(small, 0, "unshadowed+ao", 16)
    path = save_baked(baked, tmp_path / "l0.vtp")
    back = load_baked(path)
    from shvis.bake.baked import transfer_of

    t = transfer_of(back)
    assert t.shape == (small.n_points, 1)
    # Y_00 = 1 / sqrt(4 pi) and T_00 = (1/pi) int cos Y_00 = 1 / sqrt(4 pi) unoccluded
    np.testing.assert_allclose(t[:, 0], 1 / np.sqrt(4 * np.pi), rtol=1e-6)


def test_bake_size_limits_say_why(small):
    with pytest.raises(
        ValueError, match=r"lmax 100 with 1024 rays needs 10445824 SH multiply-adds"
    ):
        bake(small, 100, "shadowed", 1024)
    from shvis.bake.settings import BakeSettings, check_bake_size

    with pytest.raises(ValueError, match=r"lmax 60 needs 3721 coefficients per vertex = \d+ MB"):
        check_bake_size(BakeSettings(lmax=60, mode="unshadowed"), 200_000)


def test_not_a_bake(tmp_path, small):
    small.save(tmp_path / "plain.vtp")
    with pytest.raises(ValueError, match="not a shvis bake"):
        load_baked(tmp_path / "plain.vtp")


def test_shade_is_the_dot_product_and_truncates(small):
    baked = bake(small, 4, "unshadowed")
    light = np.random.default_rng(0).normal(size=(n_coeffs(2), 3))
    with pytest.warns(LmaxWarning, match="transfer has lmax 4, light lmax 2"):
        rgb = shade(baked, light, albedo=(0.5, 1.0, 2.0))
    t = np.asarray(baked["sh_transfer"], float)[:, :9]
    ao = np.asarray(baked["ao"], float)
    np.testing.assert_allclose(rgb, (t @ light) * ao[:, None] * [0.5, 1.0, 2.0], rtol=1e-6)


def test_cli_bake_with_progress_and_errors(small, tmp_path):
    small.save(tmp_path / "blob.vtp")
    out = tmp_path / "out.vtp"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "shvis.cli",
            "bake",
            str(tmp_path / "blob.vtp"),
            "-o",
            str(out),
            "--lmax",
            "2",
            "--rays",
            "16",
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    assert "baked in" in res.stdout and load_baked(out).n_points == small.n_points
    res = subprocess.run(
        [sys.executable, "-m", "shvis.cli", "bake", str(tmp_path / "nope.ply")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 2 and "nope.ply: no such file" in res.stderr


def test_cli_estimator_option(small, tmp_path):
    """``--estimator`` on ``shvis bake`` and ``shvis render``: the enum's values, stored."""
    parser = build_parser()
    for command in (["bake", "m.ply"], ["render", "m.ply", "-o", "x.png"]):
        assert parser.parse_args(command).estimator == "complement"
        assert parser.parse_args([*command, "--estimator", "plain"]).estimator == "plain"
        with pytest.raises(SystemExit):
            parser.parse_args([*command, "--estimator", "clever"])
    small.save(tmp_path / "blob.vtp")
    out = tmp_path / "plain.vtp"
    assert (
        main(
            [
                "bake",
                str(tmp_path / "blob.vtp"),
                "-o",
                str(out),
                "--rays",
                "8",
                "--lmax",
                "1",
                "--estimator",
                "plain",
            ]
        )
        == 0
    )
    assert settings_of(load_baked(out)).estimator == "plain"
