"""HDR file I/O and layouts through real OpenEXR files and VTK's Radiance reader."""

import struct
import warnings

import numpy as np
import OpenEXR
import pytest

from shvis.lighting import BadPixelWarning, Environment
from shvis.lighting import synthetic as S
from shvis.lighting.hdr_io import read_exr, read_hdr, write_exr
from shvis.lighting.layouts import LAYOUTS, assemble_faces, detect_layout

SKY = S.gradient() + S.lobe((0.4, 0.5, 0.75), 6, 4.0)


def write_rgbe(path, rgb):
    """A flat (non-RLE) Radiance file written from the format's definition, as test data."""
    h, w, _ = rgb.shape
    m = rgb.max(axis=2)
    e = np.where(m > 1e-32, np.floor(np.log2(np.maximum(m, 1e-32))) + 1, -128)
    scale = np.where(m > 1e-32, 256.0 / 2.0**e, 0.0)
    mant = np.clip(np.floor(rgb * scale[..., None]), 0, 255).astype(np.uint8)
    expo = np.where(m > 1e-32, e + 128, 0).astype(np.uint8)
    data = np.concatenate([mant, expo[..., None]], axis=2)
    header = f"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {h} +X {w}\n".encode()
    path.write_bytes(header + data.tobytes())


def test_exr_round_trip_is_exact_and_the_file_is_what_other_readers_see(tmp_path):
    env = SKY.to_environment(256)
    env.save(tmp_path / "sky.exr")
    back = Environment.load(tmp_path / "sky.exr")
    np.testing.assert_array_equal(back.data, env.data)
    # what another reader sees: OpenEXR's per-channel API (not the interleaved "RGB" view
    # the loader uses), rows top-down, and the top row is the sky's +Y pole
    f = OpenEXR.File(str(tmp_path / "sky.exr"), separate_channels=True)
    channels = f.channels()
    assert f.header()["compression"] == OpenEXR.ZIP_COMPRESSION
    rgb = np.stack([channels[c].pixels for c in "RGB"], axis=-1)
    assert rgb.dtype == np.float32 and rgb.shape == env.data.shape
    np.testing.assert_array_equal(rgb, env.data)
    pole = SKY.radiance(np.array([[0.0, 1.0, 0.0]]))[0]
    np.testing.assert_allclose(rgb[0].mean(axis=0), pole, rtol=0.02)


def test_half_rgba_y_tiled_and_multipart(tmp_path):
    rgb = SKY.to_environment(64).data
    alpha = np.ones(rgb.shape[:2], np.float16)
    OpenEXR.File(
        {},
        {
            "R": rgb[..., 0].astype(np.float16),
            "G": rgb[..., 1].astype(np.float16),
            "B": rgb[..., 2].astype(np.float16),
            "A": alpha,
        },
    ).write(str(tmp_path / "h.exr"))
    np.testing.assert_allclose(read_exr(tmp_path / "h.exr"), rgb, rtol=2e-3)
    # the bindings write strided views as garbage: always hand them contiguous arrays
    OpenEXR.File({}, {"Y": np.ascontiguousarray(rgb[..., 1])}).write(str(tmp_path / "y.exr"))
    np.testing.assert_array_equal(read_exr(tmp_path / "y.exr"), np.repeat(rgb[..., 1:2], 3, 2))
    tiles = OpenEXR.TileDescription()
    tiles.xSize = tiles.ySize = 16
    OpenEXR.File({"type": OpenEXR.tiledimage, "tiles": tiles}, {"RGB": rgb}).write(
        str(tmp_path / "t.exr")
    )
    assert OpenEXR.File(str(tmp_path / "t.exr")).header()["type"] == OpenEXR.tiledimage
    np.testing.assert_array_equal(read_exr(tmp_path / "t.exr"), rgb)
    parts = [
        OpenEXR.Part({}, {"Z": rgb[..., 0]}, name="depth"),
        OpenEXR.Part({}, {"RGB": rgb}, name="beauty"),
        OpenEXR.Part({}, {"RGB": 2 * rgb}, name="second"),
    ]
    OpenEXR.File(parts).write(str(tmp_path / "m.exr"))
    np.testing.assert_array_equal(read_exr(tmp_path / "m.exr"), rgb)  # first part with colour
    np.testing.assert_array_equal(read_exr(tmp_path / "m.exr", part="second"), 2 * rgb)
    with pytest.raises(ValueError, match="no part 'nope'"):
        read_exr(tmp_path / "m.exr", part="nope")


def test_radiance_hdr_through_vtk(tmp_path):
    rgb = SKY.to_environment(64).data
    write_rgbe(tmp_path / "sky.hdr", rgb)
    got = read_hdr(tmp_path / "sky.hdr")
    assert got.shape == rgb.shape
    # RGBE: 8-bit mantissas under the pixel's largest channel, truncated: error < max / 128
    bound = rgb.max(axis=2, keepdims=True) / 128
    assert np.all(np.abs(got - rgb) <= bound)


@pytest.mark.parametrize("layout", [lay for lay in LAYOUTS if lay != "latlong"])
def test_every_cube_layout_loads_to_the_same_radiance(tmp_path, layout):
    cube = SKY.to_environment(256).to_cubemap(32)
    path = tmp_path / f"{layout}.exr"
    cube.save(path, layout=layout)
    h, w = read_exr(path).shape[:2]
    assert detect_layout(h, w) == layout
    back = Environment.load(path)
    np.testing.assert_array_equal(back.data, cube.data)
    d = np.random.default_rng(0).normal(size=(500, 3))
    np.testing.assert_allclose(back.radiance(d), cube.radiance(d), rtol=1e-6)


def test_six_face_files(tmp_path):
    cube = SKY.to_environment(128).to_cubemap(16)
    for name, face in zip(("px", "nx", "py", "ny", "pz", "nz"), cube.data, strict=True):
        write_exr(tmp_path / f"sky_{name}.exr", face)
    back = Environment.load(str(tmp_path / "sky_{face}.exr"))
    np.testing.assert_array_equal(back.data, cube.data)


def test_vertical_cross_back_face_is_turned():
    faces = np.zeros((6, 2, 2, 3), np.float32)
    faces[4, 0, 0] = 1.0  # +Z face, top-left texel
    img = assemble_faces(faces, "vcross")
    assert img[7, 3, 0] == 1.0  # bottom-right of the bottom cell after the half turn


def test_latlong_cube_latlong_round_trip():
    env = SKY.to_environment(512)
    back = env.to_cubemap().to_latlong(512)
    ref = env.project(4)
    assert np.abs(back.project(4) - ref).max() < 5e-3 * np.abs(ref).max()


def test_radiance_is_seamless():
    """Bilinear lookups agree on both sides of the phi seam, at the poles and cube edges."""
    env = SKY.to_environment(128)
    eps = 1e-7
    seam = np.array([[-eps, 0.3, -1.0], [eps, 0.3, -1.0]])
    a, b = env.radiance(seam)
    np.testing.assert_allclose(a, b, rtol=1e-4)
    poles = np.array([[eps, 1.0, 0.0], [-eps, 1.0, 0.0], [0.0, 1.0, eps]])
    r = env.radiance(poles)
    np.testing.assert_allclose(r, r[:1].repeat(3, 0), rtol=1e-4)
    cube = env.to_cubemap(32)
    edge = np.array([[1.0, 0.2, 1.0 - eps], [1.0 - eps, 0.2, 1.0]])
    a, b = cube.radiance(edge)
    np.testing.assert_allclose(a, b, rtol=1e-4)


def test_bad_pixels_counted_clamped_and_warned(tmp_path):
    rgb = SKY.to_environment(64).data.copy()
    rgb[0, 0, 0] = np.nan
    rgb[1, 1, 1] = np.inf
    rgb[2, 2, 2] = -5.0
    write_exr(tmp_path / "bad.exr", rgb)
    with pytest.warns(BadPixelWarning, match=r"bad\.exr: clamped 1 NaN, 1 Inf and 1 negative"):
        env = Environment.load(tmp_path / "bad.exr")
    assert env.bad_pixels.total == 3
    assert np.all(np.isfinite(env.data)) and env.data.min() >= 0
    assert np.all(np.isfinite(env.project(4)))


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda p: None, "no such file"),
        (lambda p: p.write_text("not an exr"), "not an OpenEXR file"),
        (lambda p: p.write_bytes(b"\x76\x2f\x31\x01" + b"\x00" * 40), "corrupt OpenEXR file"),
    ],
)
def test_unreadable_files_name_the_file(tmp_path, make, match):
    path = tmp_path / "broken.exr"
    make(path)
    with pytest.raises((ValueError, FileNotFoundError), match=match):
        Environment.load(path)


def test_truncated_exr(tmp_path):
    write_exr(tmp_path / "full.exr", SKY.to_environment(128).data)
    data = (tmp_path / "full.exr").read_bytes()
    (tmp_path / "cut.exr").write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="cut.exr"):
        Environment.load(tmp_path / "cut.exr")


def test_unsupported_aspect_and_zero_size():
    with pytest.raises(ValueError, match="cannot tell the layout of a 30 x 10"):
        Environment.from_array(np.ones((10, 30, 3), np.float32))
    with pytest.raises(ValueError, match="zero size"):
        Environment.from_array(np.ones((0, 0, 3), np.float32))
    with pytest.raises(ValueError, match="unknown HDR image type"):
        Environment.load(__file__)


def test_clean_input_gives_no_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Environment.from_array(np.ones((8, 16, 3), np.float32))


def test_write_is_atomic(tmp_path, monkeypatch):
    target = tmp_path / "out.exr"
    write_exr(target, np.ones((4, 8, 3), np.float32))
    before = target.read_bytes()

    def boom(*args, **kwargs):
        raise RuntimeError("disk full")

    monkeypatch.setattr(OpenEXR.File, "write", boom)
    with pytest.raises(RuntimeError):
        write_exr(target, np.zeros((4, 8, 3), np.float32))
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.exr"]


def test_struct_sanity_of_test_writer(tmp_path):
    write_rgbe(tmp_path / "one.hdr", np.full((1, 1, 3), 1.0, np.float32))
    assert struct.unpack("4B", (tmp_path / "one.hdr").read_bytes()[-4:]) == (128, 128, 128, 129)


def test_repr_is_short():
    text = repr(SKY.to_environment(256))
    assert text.startswith("Environment(latlong 128x256") and len(text) < 120
