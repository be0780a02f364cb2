"""shvis export: the .glb holds what was written, and its colours are the CPU model's.

Every oracle here is computed without the export code: the file is decoded with pygltflib
and numpy (gltf_reader.py), the colours are ``albedo pi sum_i L_i T_i (AO^k)`` from the
bake's transfer and ``Environment.project`` directly, the lights' part from their texels.
"""

from dataclasses import asdict

import numpy as np
import pygltflib
import pytest

from shvis.bake.baked import BakedMesh
from shvis.bake.cache import load_baked
from shvis.cli import main
from shvis.export.baked_light import baked_light
from shvis.lighting.lights import extract_lights
from tests.export.gltf_reader import read_glb

ALBEDO = (0.8, 0.6, 0.4)


def export(vtp, out, *extra):
    status = main(["export", str(vtp), "--env", "sky", "-o", str(out), *extra])
    assert status == 0
    return read_glb(out)


def test_the_glb_round_trips_geometry_transfer_and_extras(shadowed_vtp, sky, tmp_path):
    gltf, attributes, triangles, extras = export(shadowed_vtp, tmp_path / "blob.glb")
    mesh = load_baked(shadowed_vtp)
    baked = BakedMesh.from_polydata(mesh)
    n = 9  # lmax 2
    assert gltf.asset.version == "2.0"
    np.testing.assert_array_equal(attributes["POSITION"], np.asarray(mesh.points, np.float32))
    np.testing.assert_array_equal(attributes["NORMAL"], np.asarray(baked.normals, np.float32))
    np.testing.assert_array_equal(triangles, mesh.regular_faces)
    np.testing.assert_array_equal(attributes["_AO"], baked.ao)
    # the transfer: coefficient i is component i % 4 of _SH_T{i // 4}, zeros after the last
    names = [f"_SH_T{k}" for k in range(3)]
    assert extras["attributes"]["transfer"] == names
    assert "_SH_T3" not in attributes
    packed = np.concatenate([attributes[name] for name in names], axis=1)
    np.testing.assert_array_equal(packed[:, :n], baked.transfer)
    assert not packed[:, n:].any()
    # POSITION carries its bounds (required by glTF)
    position = gltf.accessors[gltf.meshes[0].primitives[0].attributes.POSITION]
    np.testing.assert_array_equal(position.min, attributes["POSITION"].min(axis=0))
    np.testing.assert_array_equal(position.max, attributes["POSITION"].max(axis=0))
    # extras: the light, the bake, conventions
    assert extras["lmax"] == 2 and extras["format"] == 1
    np.testing.assert_allclose(extras["light"]["sh"], sky.project(2), rtol=1e-12, atol=1e-15)
    assert "lights" not in extras["light"] and "residual_sh" not in extras["light"]
    assert extras["bake"] == asdict(baked.settings)
    assert extras["source_hash"] == baked.source_hash
    assert extras["ao_exponent"] == 0.0  # shadowed: the visibility is inside T
    assert "+Y up" in extras["conventions"]["frame"]
    assert "i = l(l+1) + m" in extras["conventions"]["sh_index"]
    assert extras["conventions"]["colors"] == "linear"
    # the whole of the extras, as the exporter held them before writing
    written = baked_light(mesh, sky, name="blob-shadowed").extras
    assert extras == {
        **written,
        "attributes": {"transfer": names, "ao": "_AO", "color": "COLOR_0"},
    }
    # a plain glTF viewer shows the colours as they are
    assert gltf.materials[0].extensions == {"KHR_materials_unlit": {}}
    assert "KHR_materials_unlit" in gltf.extensionsUsed


@pytest.mark.parametrize(
    ("fixture", "lmax", "ao_power"), [("shadowed_vtp", 2, 0), ("ao_vtp", 3, 1)]
)
def test_colours_are_albedo_times_pi_l_dot_t(fixture, lmax, ao_power, sky, tmp_path, request):
    vtp = request.getfixturevalue(fixture)
    _, attributes, _, extras = export(vtp, tmp_path / "out.glb", "--albedo", "0.8,0.6,0.4")
    baked = BakedMesh.from_polydata(load_baked(vtp))
    transfer = np.asarray(baked.transfer, np.float64)
    ao = np.asarray(baked.ao, np.float64)[:, None] ** ao_power  # unshadowed+ao: times AO
    irradiance = np.pi * (transfer @ sky.project(lmax)) * ao
    expected = np.maximum(irradiance, 0.0) * np.array(ALBEDO)
    assert expected.max() > 0.5 and (irradiance < 0).sum() < len(irradiance)
    np.testing.assert_allclose(attributes["COLOR_0"], expected, rtol=2e-6, atol=1e-6)
    assert extras["albedo"] == list(ALBEDO) and extras["ao_exponent"] == ao_power


def test_lights_add_their_texels_on_a_convex_ball(ball_vtp, sky, tmp_path):
    _, attributes, _, extras = export(ball_vtp, tmp_path / "ball.glb", "--lights", "1")
    baked = BakedMesh.from_polydata(load_baked(ball_vtp))
    split = extract_lights(sky, max_lights=1)
    (light,) = split.lights
    normals = np.asarray(baked.normals, np.float64)
    # nothing on a convex ball blocks a light: its cosine visibility is the texel sum
    texel_cosine = np.maximum(normals @ light.texel_dirs.T, 0.0) @ light.texel_channels
    direct = texel_cosine * light.irradiance
    sh = np.pi * np.asarray(baked.transfer, np.float64) @ split.residual_sh(2)
    expected = np.maximum(sh + direct, 0.0)
    scale = expected.max()
    assert direct.max() > 0.5 * scale  # the sun is most of the light
    np.testing.assert_allclose(attributes["COLOR_0"], expected, atol=2e-3 * scale)
    (written,) = extras["light"]["lights"]
    np.testing.assert_allclose(written["direction"], light.direction, rtol=1e-12)
    np.testing.assert_allclose(written["irradiance"], light.irradiance, rtol=1e-12)
    np.testing.assert_allclose(extras["light"]["residual_sh"], split.residual_sh(2), rtol=1e-12)
    np.testing.assert_allclose(extras["light"]["sh"], sky.project(2), rtol=1e-12)


def test_the_cli_says_what_it_wrote(shadowed_vtp, tmp_path, capsys):
    main(["export", str(shadowed_vtp), "-o", str(tmp_path / "a.glb")])
    out = capsys.readouterr().out
    n = load_baked(shadowed_vtp).n_points
    assert f"wrote {tmp_path / 'a.glb'} ({n} vertices, lmax 2 in 3 transfer attributes" in out


def bad_inputs(tmp_path, shadowed_vtp):
    plain = tmp_path / "plain.vtp"
    mesh = load_baked(shadowed_vtp).copy()
    mesh.clear_data()
    mesh.save(str(plain))
    text = tmp_path / "notes.vtp"
    text.write_text("not a mesh\n")
    broken_map = tmp_path / "broken.exr"
    broken_map.write_bytes(b"garbage")
    return [
        (plain, "sky", "a.glb", f"{plain}: not a shvis bake"),
        (text, "sky", "a.glb", str(text)),
        (tmp_path / "missing.vtp", "sky", "a.glb", f"{tmp_path / 'missing.vtp'}: no such file"),
        (shadowed_vtp, str(broken_map), "a.glb", f"{broken_map}: not an OpenEXR file"),
        (shadowed_vtp, "sky", "a.gltf", "a.gltf: the glTF is written as binary .glb"),
    ]


def test_bad_input_names_the_file_and_exits_2(shadowed_vtp, tmp_path, capsys):
    for vtp, env, name, message in bad_inputs(tmp_path, shadowed_vtp):
        out = tmp_path / name
        status = main(["export", str(vtp), "--env", env, "-o", str(out)])
        err = capsys.readouterr().err
        assert status == 2, err
        assert err.startswith("shvis export: error: ") and message in err, err
        assert len(err.strip().splitlines()) == 1
        assert not out.exists()


def test_a_failed_write_leaves_no_file(shadowed_vtp, tmp_path, monkeypatch):
    def half_written(self, fname):
        with open(fname, "wb") as f:
            f.write(b"glTF\x02\x00")
        raise OSError("disk full")

    monkeypatch.setattr(pygltflib.GLTF2, "save_binary", half_written)
    out = tmp_path / "out" / "a.glb"
    assert main(["export", str(shadowed_vtp), "-o", str(out)]) == 2
    assert list(out.parent.iterdir()) == []
