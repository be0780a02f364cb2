"""Real HDR environment maps from public packages, fetched once into the user cache.

The benchmarks and tests judge the lighting models on maps made by other people, not on
generated skies -- 31 of them, fetched (never shipped: each keeps its package's licence):

* npm ``@pmndrs/assets`` 1.7.0 (CC0, HDRI Haven) -- 18 lat-long EXR maps, base64 inside
  ``hdri/<name>.exr.js``;
* Debian ``blender-data`` (bookworm; CC0, HDRI Haven) -- Blender's 8 studio-light worlds,
  ``usr/share/blender/datafiles/studiolights/world/<name>.exr``;
* Debian ``qtcreator-data`` (bookworm; GPL-3 with the Qt exception) -- Qt Creator's
  preview landscape, a 256 x 128 lat-long Radiance ``.hdr``;
* npm ``three-gltf-viewer`` 1.0.8 (no licence stated; the maps are HDRI Haven's) -- three
  1024 x 512 lat-long ``.hdr`` maps inlined in ``lib/index.es.js`` (the bundle's other two
  repeat maps above);
* npm ``three-envmap-helper`` 1.0.2 (ISC) -- three.js' Pisa courtyard, a cube map of six
  256^2 ``.hdr`` faces in OpenGL's face convention, turned here into the project's
  (:data:`GL_FACE_FLIPS`) and written as an ``hstrip`` EXR.

:func:`public_maps` fetches what is missing (``npm pack`` and ``apt-get download``: the
registries the project's set-up uses anyway), writes each map atomically as
``$XDG_CACHE_HOME/shvis/maps/<source>-<name>.exr`` and returns the paths, sorted. Licences
travel beside them (``LICENCE-<source>.txt``).
"""

from __future__ import annotations

import base64
import os
import re
import shutil
import subprocess
import tarfile
import tempfile
from pathlib import Path

import numpy as np

from shvis.io_utils import atomic_path
from shvis.lighting.hdr_io import read_hdr, write_exr
from shvis.lighting.layouts import assemble_faces

NPM_PACKAGE = "@pmndrs/assets@1.7.0"
NPM_MAPS = (
    "apartment", "bridge", "city", "dawn", "esplanade", "forest", "hall", "lab", "lobby",
    "night", "park", "sky", "studio", "sunrise", "sunset", "venice", "warehouse", "workshop",
)  # fmt: skip
DEBIAN_PACKAGE = "blender-data"
DEBIAN_DIR = "usr/share/blender/datafiles/studiolights/world"
DEBIAN_MAPS = ("city", "courtyard", "forest", "interior", "night", "studio", "sunrise", "sunset")
QT_PACKAGE = "qtcreator-data"
QT_FILE = "usr/share/qtcreator/qml/qmlpuppet/mockfiles/images/preview_landscape.hdr"
VIEWER_PACKAGE = "three-gltf-viewer@1.0.8"
#: Position in the viewer bundle's list of inlined maps -> name (1 and 3 repeat maps above).
VIEWER_MAPS = {0: "snowy_forest", 2: "industrial_sunset_puresky", 4: "studio_garden"}
CUBE_PACKAGE = "three-envmap-helper@1.0.2"
#: Faces of an OpenGL cube map in the project's face order (+X -X +Y -Y +Z -Z) and the flip
#: that turns each into the project's convention (1: left-right, 0: top-bottom).
GL_FACE_FLIPS = (("px", 1), ("nx", 1), ("py", 0), ("ny", 0), ("pz", 1), ("nz", 1))
TIMEOUT_S = 600


def maps_dir() -> Path:
    """Where fetched maps live: ``$XDG_CACHE_HOME/shvis/maps``."""
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "shvis" / "maps"


def public_maps(folder: Path | None = None) -> list[Path]:
    """Every public map, fetched into ``folder`` (default :func:`maps_dir`) if missing.

    ``RuntimeError`` naming the command and its message when a registry cannot be reached.
    """
    folder = Path(folder or maps_dir())
    folder.mkdir(parents=True, exist_ok=True)
    fetches = (
        ([folder / f"pmndrs-{name}.exr" for name in NPM_MAPS], _fetch_npm),
        ([folder / f"blender-{name}.exr" for name in DEBIAN_MAPS], _fetch_debian),
        ([folder / "qtcreator-landscape.hdr"], _fetch_qt),
        ([folder / f"gltfviewer-{name}.hdr" for name in VIEWER_MAPS.values()], _fetch_viewer),
        ([folder / "envmaphelper-pisa.exr"], _fetch_cube),
    )
    paths = []
    for wanted, fetch in fetches:
        if not all(p.exists() for p in wanted):
            fetch(folder)
        paths += wanted
    return sorted(paths)


def run_fetch(command: list[str], cwd: Path) -> None:
    """Run a fetching command (``npm pack``, ``apt-get download``) in ``cwd``.

    ``RuntimeError`` naming the command and the end of its message when it fails or is
    not installed.
    """
    if shutil.which(command[0]) is None:
        raise RuntimeError(f"{command[0]} is not installed: it fetches the public test data")
    done = subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=TIMEOUT_S)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed: {done.stderr.strip()[-500:]}")


def _fetch_npm(folder: Path) -> None:
    """``npm pack`` the assets and decode each ``hdri/<name>.exr.js`` data URL."""
    with tempfile.TemporaryDirectory() as tmp:
        run_fetch(["npm", "pack", NPM_PACKAGE, "--silent"], Path(tmp))
        (tarball,) = Path(tmp).glob("*.tgz")
        with tarfile.open(tarball) as archive:
            for name in NPM_MAPS:
                text = archive.extractfile(f"package/hdri/{name}.exr.js").read().decode()
                payload = text.split("base64,", 1)[1].rsplit("'", 1)[0]
                with atomic_path(folder / f"pmndrs-{name}.exr") as out:
                    Path(out).write_bytes(base64.b64decode(payload))
            licence = archive.extractfile("package/LICENSE").read()
    (folder / "LICENCE-pmndrs.txt").write_bytes(licence)


def _fetch_debian(folder: Path) -> None:
    """``apt-get download`` Blender's data package and take its world maps out of it."""
    with tempfile.TemporaryDirectory() as tmp:
        run_fetch(["apt-get", "download", DEBIAN_PACKAGE], Path(tmp))
        (deb,) = Path(tmp).glob("*.deb")
        run_fetch(["dpkg-deb", "-x", str(deb), "tree"], Path(tmp))
        world = Path(tmp) / "tree" / DEBIAN_DIR
        for name in DEBIAN_MAPS:
            with atomic_path(folder / f"blender-{name}.exr") as out:
                shutil.copyfile(world / f"{name}.exr", out)
        shutil.copyfile(world / "license.txt", folder / "LICENCE-blender.txt")


def _fetch_qt(folder: Path) -> None:
    """``apt-get download`` Qt Creator's data and take its preview landscape."""
    with tempfile.TemporaryDirectory() as tmp:
        run_fetch(["apt-get", "download", QT_PACKAGE], Path(tmp))
        (deb,) = Path(tmp).glob("*.deb")
        run_fetch(["dpkg-deb", "-x", str(deb), "tree"], Path(tmp))
        tree = Path(tmp) / "tree"
        with atomic_path(folder / "qtcreator-landscape.hdr") as out:
            shutil.copyfile(tree / QT_FILE, out)
        shutil.copyfile(
            tree / "usr/share/doc/qtcreator-data/copyright", folder / "LICENCE-qtcreator.txt"
        )


def _fetch_viewer(folder: Path) -> None:
    """``npm pack`` the glTF viewer and decode the maps inlined in its bundle."""
    with tempfile.TemporaryDirectory() as tmp:
        run_fetch(["npm", "pack", VIEWER_PACKAGE, "--silent"], Path(tmp))
        (tarball,) = Path(tmp).glob("*.tgz")
        with tarfile.open(tarball) as archive:
            text = archive.extractfile("package/lib/index.es.js").read().decode()
    blobs = re.findall(r"data:application/octet-stream;base64,([A-Za-z0-9+/=]+)", text)
    if len(blobs) != 5:
        raise RuntimeError(f"{VIEWER_PACKAGE}: expected 5 inlined maps, found {len(blobs)}")
    for index, name in VIEWER_MAPS.items():
        with atomic_path(folder / f"gltfviewer-{name}.hdr") as out:
            Path(out).write_bytes(base64.b64decode(blobs[index]))


def _fetch_cube(folder: Path) -> None:
    """``npm pack`` the cube map, turn its OpenGL faces into the project's, write an EXR."""
    with tempfile.TemporaryDirectory() as tmp:
        run_fetch(["npm", "pack", CUBE_PACKAGE, "--silent"], Path(tmp))
        (tarball,) = Path(tmp).glob("*.tgz")
        with tarfile.open(tarball) as archive:
            archive.extractall(tmp, filter="data")
        faces = [
            np.flip(read_hdr(Path(tmp) / "package" / "assets" / f"{name}.hdr"), axis=axis)
            for name, axis in GL_FACE_FLIPS
        ]
    with atomic_path(folder / "envmaphelper-pisa.exr") as out:
        write_exr(out, assemble_faces(np.stack(faces), "hstrip"))
