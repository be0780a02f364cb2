"""Session files (``.shvis.json``): a workbench scene saved and opened again, free of Qt.

A session names its inputs, never their data: each mesh by its source file, how it was
read and its bake settings (opening bakes it again through the bake cache, so a cached
bake is found, not redone), the environment by its file or ``"sky"`` (the built-in sun
and sky). With them: the display state (a camera response by its file), the environment
angles (degrees, ``R_env = Ry(yaw) Rx(pitch) Rz(roll)``), the number of lights taken out
of the map, the lamps (world units), each mesh's rotation (object to world), translation
(world units), pose (degrees) and visibility, and the camera (the view's position, focal
point, up vector and view angle in degrees; the window applies it).

Format (:data:`VERSION` 1), JSON::

    {"version": 1, "environment": {"source": "sky" | path, "up": "y" | "z"} | null,
     "env_angles": [yaw, pitch, roll], "max_lights": n, "lamp_strength": s,
     "lamps": [{"kind": "sphere", "position", "radius", "radiance"} |
               {"kind": "rect", "position", "u", "v", "radiance"}],
     "neighbours": bool, "auto_exposure": bool, "display": {DisplayState fields},
     "meshes": [{"name", "source", "load_options", "bake", "rotation", "translation",
                 "pose", "visible"}], "selected": index | null, "camera": {...} | null}

Relative paths are taken from the session file's folder. Files are written atomically; a
file that cannot be read, is not a version-1 session or names a missing input raises
``ValueError`` naming the file and what is wrong -- before the model is touched.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from shvis.app.model import MeshEntry, SceneModel
from shvis.bake import bake_cached
from shvis.bake.baked import BakedMesh, mesh_hash
from shvis.bake.cache import cache_path, load_baked
from shvis.bake.settings import BakeSettings
from shvis.io_utils import atomic_path
from shvis.lighting import Environment
from shvis.lighting.environment import UP_Z_ROTATION
from shvis.lighting.local import NearLight, RectLight, SphereLight
from shvis.lighting.report import BUILTIN_SKY, load_environment
from shvis.lighting.synthetic import sun_sky
from shvis.lighting.tonemap import CameraResponse
from shvis.mesh import load_mesh
from shvis.shading.display import DisplayState

VERSION = 1
SUFFIX = ".shvis.json"
#: The camera's keys: position, focal point, up (world units / unit vector), angle (degrees).
CAMERA_KEYS = ("position", "focal_point", "view_up", "view_angle")


def session_dict(model: SceneModel, camera: dict | None = None) -> tuple[dict, list[str]]:
    """The session of ``model`` as JSON-ready data, and the meshes left out.

    A mesh without a source file (a generated demo mesh, a keyframed bake) cannot be named
    and is left out; so is an environment that is neither a file nor the built-in sky.
    """
    left_out: list[str] = []
    meshes = []
    kept: list[int] = []
    for index, entry in enumerate(model.meshes):
        settings = BakedMesh.from_polydata(entry.baked).settings
        if entry.source is None or entry.keyframes is not None or settings is None:
            left_out.append(entry.name)
            continue
        kept.append(index)
        meshes.append(
            {
                "name": entry.name,
                "source": str(Path(entry.source).resolve()),
                "load_options": dict(entry.load_options),
                "bake": dataclasses.asdict(settings),
                "rotation": entry.rotation.tolist(),
                "translation": entry.translation.tolist(),
                "pose": entry.pose,
                "visible": entry.visible,
            }
        )
    environment = _environment_dict(model.environment)
    if model.environment is not None and environment is None:
        left_out.append(f"environment {model.environment.source}")
    selected = kept.index(model.selected) if model.selected in kept else None
    data = {
        "version": VERSION,
        "environment": environment,
        "env_angles": list(model.env_angles),
        "max_lights": model.max_lights,
        "lamp_strength": model.lamp_strength,
        "lamps": [_lamp_dict(lamp) for lamp in model.lamps],
        "neighbours": model.neighbours,
        "auto_exposure": model.auto_exposure,
        "display": _display_dict(model.display),
        "meshes": meshes,
        "selected": selected,
        "camera": None if camera is None else {k: _plain(camera[k]) for k in CAMERA_KEYS},
    }
    return data, left_out


def save_session(path: Path | str, model: SceneModel, camera: dict | None = None) -> list[str]:
    """Write ``model``'s session to ``path`` atomically; returns what was left out."""
    data, left_out = session_dict(model, camera)
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2) + "\n")
    return left_out


def load_session(path: Path | str, model: SceneModel) -> dict | None:
    """Open the session in ``path`` into ``model``, all at once; returns its camera.

    Every input is read (and baked, through the cache) before the model changes: on any
    error ``ValueError`` names the file and the problem and the model is as it was.
    """
    path = Path(path)
    data = read_session(path)
    try:
        scene = _build(data, path.parent)
    except (KeyError, TypeError, IndexError) as exc:
        raise ValueError(f"{path}: not a valid session: bad or missing {exc}") from None
    except (ValueError, OSError) as exc:
        raise ValueError(f"{path}: {exc}") from None
    camera = scene.pop("camera")
    model.load_scene(**scene)
    return camera


def read_session(path: Path | str) -> dict:
    """The JSON of a version-1 session file; ``ValueError`` naming the file otherwise."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such session file")
    try:
        data = json.loads(path.read_text())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path}: not a session file (not JSON: {exc})") from None
    if not isinstance(data, dict) or "version" not in data:
        raise ValueError(f'{path}: not a session file (no "version")')
    if data["version"] != VERSION:
        raise ValueError(
            f"{path}: session version {data['version']!r}; this shvis reads version {VERSION}"
        )
    return data


def _build(data: dict, folder: Path) -> dict:
    """``load_scene``'s arguments (and the camera) from a session's JSON."""
    env_spec = data["environment"]
    environment = None
    if env_spec is not None:
        source = env_spec["source"]
        if source != BUILTIN_SKY:
            source = str(_existing(folder, source, "environment"))
        environment = load_environment(source, up=env_spec.get("up", "y"))
    meshes = [_mesh(spec, folder) for spec in data["meshes"]]
    display = _display(data["display"], folder)
    camera = data.get("camera")
    if camera is not None:
        camera = {k: camera[k] for k in CAMERA_KEYS}
    return {
        "environment": environment,
        "meshes": meshes,
        "display": display,
        "env_angles": tuple(float(a) for a in data["env_angles"]),
        "max_lights": int(data["max_lights"]),
        "lamps": tuple(_lamp(spec) for spec in data["lamps"]),
        "lamp_strength": float(data["lamp_strength"]),
        "neighbours": bool(data["neighbours"]),
        "auto_exposure": bool(data["auto_exposure"]),
        "selected": data["selected"],
        "camera": camera,
    }


def _existing(folder: Path, name: str, what: str) -> Path:
    path = folder / Path(name).expanduser()
    if not path.is_file():
        raise ValueError(f"the {what} {path} is missing")
    return path


def _mesh(spec: dict, folder: Path) -> MeshEntry:
    """A mesh entry from its file: a shvis bake as it is, any other mesh baked (cached)."""
    source = _existing(folder, spec["source"], "mesh")
    settings = BakeSettings(**spec["bake"]).validate()
    options = dict(spec.get("load_options", {}))
    baked = None
    if source.suffix.lower() == ".vtp":
        try:
            baked = load_baked(source)
        except ValueError:
            baked = None  # a plain .vtp mesh: bake it
    if baked is None:
        mesh = load_mesh(source, warn=False, **options)
        key = cache_path(spec["name"], mesh_hash(mesh), settings)
        baked, _ = bake_cached(mesh, key, **dataclasses.asdict(settings))
    return MeshEntry(
        spec["name"],
        baked,
        str(source),
        rotation=np.asarray(spec["rotation"], dtype=np.float64).reshape(3, 3),
        translation=spec["translation"],
        visible=bool(spec["visible"]),
        pose=float(spec["pose"]),
        load_options=options,
    )


def _environment_dict(env: Environment | None) -> dict | None:
    if env is None:
        return None
    up = "z" if np.allclose(env.orientation, UP_Z_ROTATION) else "y"
    if env.source == _sky_source():
        return {"source": BUILTIN_SKY, "up": up}
    if Path(env.source).is_file():
        return {"source": str(Path(env.source).resolve()), "up": up}
    return None


def _sky_source() -> str:
    """The ``source`` of the built-in sky (:func:`shvis.lighting.report.load_environment`)."""
    return f"synthetic {sun_sky().name}"


def _display_dict(display: DisplayState) -> dict:
    fields = dataclasses.asdict(display)
    response = display.response
    if response is not None and not Path(response.name).is_file():
        raise ValueError(f"the camera response {response.name!r} is not a file to name")
    fields["response"] = None if response is None else str(Path(response.name).resolve())
    fields["albedo"] = list(display.albedo)
    return fields


def _display(spec: dict, folder: Path) -> DisplayState:
    fields = dict(spec)
    if fields.get("response") is not None:
        fields["response"] = CameraResponse.load(
            _existing(folder, fields["response"], "camera response")
        )
    fields["albedo"] = tuple(fields["albedo"])
    return DisplayState(**fields)


def _lamp_dict(lamp: NearLight) -> dict:
    if isinstance(lamp, SphereLight):
        return {
            "kind": "sphere",
            "position": lamp.position.tolist(),
            "radius": float(lamp.radius),
            "radiance": lamp.radiance.tolist(),
        }
    return {
        "kind": "rect",
        "position": lamp.position.tolist(),
        "u": lamp.u.tolist(),
        "v": lamp.v.tolist(),
        "radiance": lamp.radiance.tolist(),
    }


def _lamp(spec: dict) -> NearLight:
    kind = spec["kind"]
    if kind == "sphere":
        return SphereLight(spec["position"], float(spec["radius"]), spec["radiance"])
    if kind == "rect":
        return RectLight(spec["position"], spec["u"], spec["v"], spec["radiance"])
    raise ValueError(f"unknown lamp kind {kind!r}; choose sphere or rect")


def _plain(value):
    """A camera value as JSON: numbers and lists of numbers."""
    array = np.asarray(value, dtype=np.float64)
    return array.tolist()
