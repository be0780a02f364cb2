"""BakedMesh owns the point-data layout: old files load, the layout round-trips, no key leaks.

Oracles: a ``.vtp`` written by the code before the layout had a type (main at 250c00b, a
291-vertex blob baked shadowed at lmax 2, 32 rays, seed 4) and a fresh bake of the same
mesh with the same settings -- the plain estimator, the only one then -- which must match
it bit for bit (the bake is deterministic per vertex id and seed); the grep below reads the
package's own source.
"""

import re
from pathlib import Path

import numpy as np
import pytest

import shvis
from shvis.bake import BakedMesh, BakeSettings, bake, load_baked, save_baked
from shvis.mesh import generate as G

DATA = Path(__file__).parents[1] / "data"
OLD_FILE = DATA / "blob-l2-shadowed-main-250c00b.vtp"
PACKAGE = Path(shvis.__file__).parent
#: Modules allowed to spell the bake's point-data and field-data keys.
OWNERS = {PACKAGE / "bake" / "baked.py", PACKAGE / "bake" / "cache.py"}
#: The keys, as they would appear in source: a quoted name or an f-string prefix.
RAW_KEY = re.compile(
    r"""["'](sh_transfer|bent_normal|bake_(lmax|mode|rays|seed|scheme|offset|bounces|albedo|estimator|source_hash))["']"""
    r"""|f["']bake_\{|\[["']ao["']\]"""
)


def test_a_file_written_before_the_type_existed_loads_and_equals_a_fresh_bake():
    old = BakedMesh.from_polydata(load_baked(OLD_FILE))
    # no bake_estimator in the file: the plain estimator, the only one when it was written
    assert "estimator" not in old.stored_settings
    assert old.settings == BakeSettings(lmax=2, mode="shadowed", rays=32, seed=4, estimator="plain")
    assert old.transfer.shape == (291, 9) and old.ao.shape == (291,)
    assert old.bent_normal.shape == (291, 3)
    again = BakedMesh.from_polydata(
        bake(G.blob(300, seed=3), 2, "shadowed", 32, seed=4, estimator="plain")
    )
    assert old.source_hash == again.source_hash
    np.testing.assert_array_equal(old.transfer, again.transfer)
    np.testing.assert_array_equal(old.ao, again.ao)
    np.testing.assert_array_equal(old.bent_normal, again.bent_normal)


def test_the_layout_round_trips_through_a_file(tmp_path):
    mesh = G.blob(200, seed=1)
    rng = np.random.default_rng(0)
    transfer, ao, bent = (
        rng.random((mesh.n_points, 4)),
        rng.random(mesh.n_points),
        rng.random((mesh.n_points, 3)),
    )
    settings = BakeSettings(lmax=1, mode="unshadowed+ao", rays=8, seed=2)
    made = BakedMesh.create(mesh, transfer, ao, bent, settings, source_hash="abc")
    back = BakedMesh.from_polydata(load_baked(save_baked(made.to_polydata(), tmp_path / "b.vtp")))
    np.testing.assert_array_equal(back.transfer, transfer.astype(np.float32))
    np.testing.assert_array_equal(back.ao, ao.astype(np.float32))
    np.testing.assert_array_equal(back.bent_normal, bent.astype(np.float32))
    assert back.settings == settings and back.mode == "unshadowed+ao" and back.lmax == 1
    assert back.source_hash == "abc"
    assert "Normals" in back.to_polydata().point_data  # the source mesh's arrays stay


def test_one_column_transfer_reads_as_a_matrix():
    baked = BakedMesh.from_polydata(bake(G.blob(100, seed=0), 0, "unshadowed"))
    assert baked.transfer.shape == (baked.n_points, 1) and baked.lmax == 0


def test_an_unbaked_mesh_is_refused_with_the_way_out():
    with pytest.raises(ValueError, match="bake it first"):
        BakedMesh.from_polydata(G.blob(100, seed=0))


def test_no_module_outside_the_owners_spells_a_point_data_key():
    leaks = [
        f"{path.relative_to(PACKAGE.parent)}:{number}: {line.strip()}"
        for path in sorted(PACKAGE.rglob("*.py"))
        if path not in OWNERS
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if RAW_KEY.search(line)
    ]
    assert not leaks, "\n".join(leaks)


def test_the_grep_sees_a_leak():
    """The pattern catches each way a key has been spelled in this code base."""
    for line in (
        'mesh.point_data["sh_transfer"]',
        "out.field_data[f'bake_{key}'] = [value]",
        'np.asarray(baked["ao"])',
        'fd["bake_mode"][0]',
        'mesh.point_data["bent_normal"]',
    ):
        assert RAW_KEY.search(line), line
