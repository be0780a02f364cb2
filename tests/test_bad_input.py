"""Every bad input of every format the README claims: one line naming file and reason.

Files are made the way users get them broken: a text file renamed, a download cut short
(truncated at several points), an empty file. The CLI must exit non-zero with exactly one
line on stderr -- no VTK or OpenEXR output, no Python warnings, no traceback.
"""

import struct

import numpy as np
import pytest
import pyvista as pv

from shvis.lighting.hdr_io import write_exr
from tests.test_cli import run_shvis


def radiance_hdr(path, h=32, w=64):
    """A flat (uncompressed) RGBE file written by hand."""
    header = f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {h} +X {w}\n".encode()
    path.write_bytes(header + bytes([128, 128, 128, 129]) * (h * w))


def make_bad(path, good_files, source, what):
    """A renamed text file (``source`` None) or ``source = (good name, fraction kept)``."""
    if source is None:
        path.write_text(f"these are words, not {what}\n" * 40)
    else:
        data = (good_files / source[0]).read_bytes()
        path.write_bytes(data[: int(len(data) * source[1])])
    return path


def one_line(res, name, reason):
    lines = res.stderr.strip().splitlines()
    assert res.returncode != 0
    assert len(lines) == 1, res.stderr
    assert name in lines[0] and reason in lines[0], lines[0]


@pytest.fixture(scope="module")
def good_files(tmp_path_factory):
    root = tmp_path_factory.mktemp("good")
    sphere = pv.Sphere(theta_resolution=24, phi_resolution=24)
    sphere.save(root / "good.ply", binary=False)
    sphere.save(root / "good.obj")
    sphere.save(root / "good.stl", binary=True)
    sphere.save(root / "good.vtp")
    sphere.save(root / "good.vtk", binary=False)
    write_exr(root / "good.exr", np.random.default_rng(0).random((64, 128, 3), np.float32))
    radiance_hdr(root / "good.hdr")
    return root


MESH_CASES = [
    ("text.ply", None, "not a PLY file"),
    ("text.stl", None, "not an ASCII STL"),
    ("cut.ply", ("good.ply", 0.6), "file cut short"),
    ("cut.obj", ("good.obj", 0.7), "file cut short"),
    ("cut.stl", ("good.stl", 0.5), "file cut short: 26442 of 52884 bytes"),
    ("cut.vtp", ("good.vtp", 0.5), "unreadable VTP file"),
    ("cut.vtk", ("good.vtk", 0.3), "file cut short"),
    ("cut-early.obj", ("good.obj", 0.02), "file cut short"),
    ("text.vtk", None, "unreadable VTK file"),
    ("empty.obj", ("good.obj", 0.0), "empty file"),
    ("empty.wrl", ("good.obj", 0.0), "empty file"),
]


@pytest.mark.parametrize("name, source, reason", MESH_CASES)
def test_bad_mesh_files_give_one_line(tmp_path, good_files, name, source, reason):
    path = make_bad(tmp_path / name, good_files, source, "a mesh")
    res = run_shvis("bake", str(path), "-o", str(tmp_path / "out.vtp"), "--lmax", "1")
    one_line(res, name, reason)


@pytest.mark.parametrize(
    "name, source, reason",
    [
        ("text.exr", None, "not an OpenEXR file"),
        ("cut-early.exr", ("good.exr", 0.05), "truncated or corrupt OpenEXR file"),
        ("cut-late.exr", ("good.exr", 0.95), "truncated or corrupt OpenEXR file"),
        ("empty.exr", ("good.exr", 0.0), "empty file"),
        ("text.hdr", None, "not a Radiance HDR"),
        ("cut.hdr", ("good.hdr", 0.5), "truncated or corrupt Radiance HDR file"),
        ("empty.hdr", ("good.hdr", 0.0), "empty file"),
    ],
)
def test_bad_environment_files_give_one_line(tmp_path, good_files, name, source, reason):
    path = make_bad(tmp_path / name, good_files, source, "an image")
    res = run_shvis("env", "info", str(path))
    assert res.stdout == ""
    one_line(res, name, reason)


def test_good_files_read_without_a_word(good_files):
    for name in ("good.exr", "good.hdr"):
        res = run_shvis("env", "info", str(good_files / name))
        assert res.returncode == 0 and res.stderr == "", res.stderr
    assert struct.unpack("4B", (good_files / "good.hdr").read_bytes()[-4:]) == (128, 128, 128, 129)
