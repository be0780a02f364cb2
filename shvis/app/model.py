"""The workbench's state, free of Qt: environment, light, display settings, meshes.

Panels and the 3-D view connect to :attr:`SceneModel.events` (psygnal, as napari does)
and change state only through the setters here. Units: exposure in stops, rotation
angles in degrees (``R_env = Ry(yaw) Rx(pitch) Rz(roll)``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pyvista as pv
from psygnal import Signal, SignalGroup

from shvis.accuracy.reference import Placement, ReferenceIrradiance
from shvis.bake.baked import BakedMesh
from shvis.bake.keyframes import KeyframeBake
from shvis.lighting import Environment
from shvis.lighting.bands import LmaxChoice, choose_lmax
from shvis.lighting.dominant import default_lights
from shvis.lighting.irradiance import auto_exposure
from shvis.lighting.lights import DirectionalLight, LightSplit, extract_lights
from shvis.lighting.local import NearLight
from shvis.lighting.reflection import Material
from shvis.lighting.ringing import Ringing, ringing
from shvis.sh import rotate
from shvis.sh.euler import euler_yaw_pitch_roll
from shvis.shading.display import DisplayState, mode_fits

#: The live lmax when no mesh bounds it.
DEFAULT_MAX_LMAX = 10
#: Lights the workbench takes out of a map at most.
MAX_LIGHTS = 8


class SceneEvents(SignalGroup):
    """Events of :class:`SceneModel`; each carries no payload (read the model)."""

    environment = Signal()  # a new environment (and so new light)
    light = Signal()  # the light coefficients changed (rotation, lmax)
    display = Signal()  # any DisplayState field (lmax also emits ``light``)
    meshes = Signal()  # a mesh was added, replaced or removed
    selection = Signal()
    visibility = Signal()  # a mesh was shown or hidden
    pose = Signal()  # a keyframed mesh's moving part was posed
    lamp = Signal()  # the near lamp was added, moved, changed or removed


@dataclass
class MeshEntry:
    """One baked mesh in the scene."""

    name: str
    baked: pv.PolyData
    source: str | None = None
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))  # object -> world
    #: Where the object's origin sits in the world (world units).
    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    visible: bool = True
    warnings: tuple[str, ...] = ()  # what loading and baking said about the file
    #: A keyframed bake of a moving part; ``baked`` is then its bake at ``pose`` (degrees).
    keyframes: KeyframeBake | None = None
    pose: float = 0.0
    #: Mirror layers by part id (:mod:`shvis.lighting.reflection`); empty: all diffuse.
    materials: dict[int, Material] = field(default_factory=dict)
    #: How ``source`` was read (``orient`` and ``up`` of :func:`shvis.mesh.load_mesh`).
    load_options: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.keyframes is not None:
            self.baked = self.keyframes.at(self.pose)
        BakedMesh.from_polydata(self.baked)  # an (N, n) transfer, or ValueError before it joins
        self.rotation = np.asarray(self.rotation, dtype=np.float64)
        self.translation = np.asarray(self.translation, dtype=np.float64).reshape(3)

    @property
    def lmax(self) -> int:
        """Band limit of the bake."""
        return BakedMesh.from_polydata(self.baked).lmax

    @property
    def placement(self) -> Placement:
        """The bake as it sits in the world now (its reference is traced there)."""
        return Placement(self.baked, self.rotation, self.translation)


@dataclass(frozen=True)
class SceneSnapshot:
    """What undo restores: display, environment angles, lamps, lights, each mesh's pose.

    ``placements`` holds, per mesh (by identity), its rotation and translation as nested
    tuples and its pose in degrees; two snapshots are equal when all of it is.
    """

    display: DisplayState
    auto_exposure: bool
    env_angles: tuple[float, float, float]
    lamps: tuple[int, ...]  # identities of the lamp objects (lamps are replaced, not mutated)
    lamp_strength: float
    placements: tuple[tuple[int, tuple, tuple, float], ...]
    max_lights: int
    auto_lights: bool
    #: The objects behind the identities above (not compared).
    lamp_objects: tuple[NearLight, ...] = field(compare=False, default=())
    entries: tuple[MeshEntry, ...] = field(compare=False, default=())


@dataclass
class SceneModel:
    """Everything the workbench shows."""

    environment: Environment | None = None
    env_angles: tuple[float, float, float] = (0.0, 0.0, 0.0)
    display: DisplayState = field(default_factory=DisplayState)
    meshes: list[MeshEntry] = field(default_factory=list)
    selected: int | None = None
    picked_vertex: int | None = None  # a vertex of the selected mesh (its bake rays)
    highlighted: bool = False  # draw the selection's bounding box (after a pick)
    #: Meter each new environment (:func:`shvis.lighting.irradiance.auto_exposure`)
    #: until the user sets an exposure.
    auto_exposure: bool = True
    #: Suns and lamps taken out of the map as shadowed lights (0: pure SH).
    max_lights: int = 0
    #: Choose :attr:`max_lights` for each new environment by its dominant light
    #: (:func:`shvis.lighting.dominant.default_lights`) until the user sets it; the
    #: workbench window turns this on, a bare model leaves the lights as they are.
    auto_lights: bool = False
    #: What the last automatic choice of lights found, one line ("" before any).
    lights_note: str = ""
    #: Near sphere lights (world units), distance-weighted at :attr:`lamp_strength`.
    lamps: tuple[NearLight, ...] = ()
    lamp_strength: float = 1.0
    #: The visible meshes light each other (:mod:`shvis.render.neighbourhood`).
    neighbours: bool = False

    def __post_init__(self) -> None:
        self.events = SceneEvents()
        self._light_cache: dict[tuple, np.ndarray] = {}
        self._split_cache: dict[tuple, LightSplit] = {}
        self._ringing_cache: dict[tuple, Ringing] = {}
        self._references: dict[int, tuple[tuple, ReferenceIrradiance]] = {}
        self._choice: LmaxChoice | None = None

    # ------------------------------------------------------------------ queries
    @property
    def lmax(self) -> int:
        """Bands shown (``display.lmax``)."""
        return self.display.lmax

    @property
    def max_lmax(self) -> int:
        """The largest lmax every mesh was baked with (the live lmax cannot exceed it)."""
        return _max_lmax(self.meshes)

    def env_rotation(self) -> np.ndarray:
        """``R_env`` from the yaw, pitch, roll angles (degrees)."""
        return euler_yaw_pitch_roll(*self.env_angles)

    def oriented_environment(self) -> Environment:
        """The environment with the current rotation applied."""
        if self.environment is None:
            raise ValueError("no environment loaded")
        return self.environment.rotated(self.env_rotation())

    def light(self) -> np.ndarray:
        """World-frame SH light (n^2, 3) at the current lmax and rotation.

        With :attr:`max_lights` > 0, the residual's: the map less its extracted lights
        (:meth:`~shvis.lighting.lights.LightSplit.residual_sh`).
        """
        if self.environment is None:
            raise ValueError("no environment loaded")
        key = (id(self.environment), self.lmax, self.max_lights)
        if key not in self._light_cache:
            split = self.split()
            self._light_cache = {
                key: self.environment.project(self.lmax)
                if split is None
                else split.residual_sh(self.lmax)
            }
        return rotate(self._light_cache[key], self.env_rotation())

    def ringing(self) -> Ringing | None:
        """Where the shown light (SH at the current lmax + lights) rings negative.

        None without an environment. The share of directions does not change as the
        light turns.
        """
        if self.environment is None:
            return None
        key = (id(self.environment), self.lmax, self.max_lights)
        if key not in self._ringing_cache:
            self.light()  # fills the light cache for this key
            split = self.split()
            lights = () if split is None else split.lights
            self._ringing_cache = {key: ringing(self._light_cache[key], lights)}
        return self._ringing_cache[key]

    def split(self) -> LightSplit | None:
        """The environment (unrotated) split into :attr:`max_lights` lights; None at 0."""
        if self.environment is None or not self.max_lights:
            return None
        key = (id(self.environment), self.max_lights)
        if key not in self._split_cache:
            self._split_cache = {key: extract_lights(self.environment, self.max_lights)}
        return self._split_cache[key]

    def lights(self) -> tuple[DirectionalLight, ...]:
        """The extracted lights in the world frame (turned with the environment)."""
        split = self.split()
        if split is None:
            return ()
        R = self.env_rotation()
        return tuple(light.rotated(R) for light in split.lights)

    def reference(self, index: int) -> ReferenceIrradiance | None:
        """Mesh ``index``'s ray-traced reference, if one holds for the current orientation."""
        stored = self._references.get(id(self.meshes[index].baked))
        if stored is None or stored[0] != self.reference_key(index):
            return None
        return stored[1]

    def unreferenced(self) -> list[int]:
        """The meshes without a reference that holds for the current orientation."""
        return [i for i in range(len(self.meshes)) if self.reference(i) is None]

    def reference_key(self, index: int) -> tuple:
        """What a reference of mesh ``index`` depends on: map, placement, pose and lamps."""
        entry = self.meshes[index]
        return (
            id(self.environment),
            self.env_angles,
            entry.rotation.tobytes(),
            entry.translation.tobytes(),
            entry.pose,
            tuple(id(lamp) for lamp in self.lamps),
        )

    def band_choice(self) -> LmaxChoice:
        """``choose_lmax`` of the current environment for irradiance at 1 % (cached)."""
        if self._choice is None and self.environment is not None:
            self._choice = choose_lmax(self.environment, "irradiance", 0.01, lmax_max=8)
        return self._choice

    def snapshot(self) -> SceneSnapshot:
        """The fields undo restores, as they are now (:meth:`restore` puts them back)."""
        return SceneSnapshot(
            display=self.display,
            auto_exposure=self.auto_exposure,
            env_angles=self.env_angles,
            lamps=tuple(id(lamp) for lamp in self.lamps),
            lamp_strength=self.lamp_strength,
            max_lights=self.max_lights,
            auto_lights=self.auto_lights,
            placements=tuple(
                (
                    id(m),
                    tuple(map(tuple, m.rotation.tolist())),
                    tuple(m.translation.tolist()),
                    m.pose,
                )
                for m in self.meshes
            ),
            lamp_objects=self.lamps,
            entries=tuple(self.meshes),
        )

    # ------------------------------------------------------------------ changes
    def restore(self, snapshot: SceneSnapshot) -> None:
        """Put back what :meth:`snapshot` took, as one change.

        Meshes removed since are skipped; lmax is clamped to what the meshes hold now.
        """
        entries = {id(m): m for m in self.meshes}
        old_display = (self.display, self.auto_exposure, self.env_angles)
        old_lamps = (self.lamps, self.lamp_strength, self.max_lights, self.auto_lights)
        old_meshes = [(m, m.rotation, m.translation, m.pose, m.baked) for m in self.meshes]

        def undo() -> None:
            self.display, self.auto_exposure, self.env_angles = old_display
            self.lamps, self.lamp_strength, self.max_lights, self.auto_lights = old_lamps
            for m, rotation, translation, pose, baked in old_meshes:
                m.rotation, m.translation, m.pose, m.baked = rotation, translation, pose, baked

        display = snapshot.display
        if display.lmax > self.max_lmax:
            limit = self.max_lmax
            mode = display.mode if mode_fits(display.mode, limit) else "sh_ao"
            display = display.replace(lmax=limit, mode=mode)
        self.display, self.auto_exposure = display, snapshot.auto_exposure
        self.env_angles = snapshot.env_angles
        self.lamps, self.lamp_strength = snapshot.lamp_objects, snapshot.lamp_strength
        self.max_lights, self.auto_lights = snapshot.max_lights, snapshot.auto_lights
        for (key, rotation, translation, pose), entry in zip(
            snapshot.placements, snapshot.entries, strict=True
        ):
            if entries.get(key) is not entry:
                continue
            entry.rotation, entry.translation = np.array(rotation), np.array(translation)
            if entry.keyframes is not None and pose != entry.pose:
                entry.pose, entry.baked = pose, entry.keyframes.at(pose)
        events = self.events
        self._transaction(undo, events.display, events.light, events.lamp, events.pose)

    def load_scene(
        self,
        environment: Environment | None,
        meshes: list[MeshEntry],
        display: DisplayState,
        env_angles: tuple[float, float, float] = (0.0, 0.0, 0.0),
        max_lights: int = 0,
        lamps: tuple[NearLight, ...] = (),
        lamp_strength: float = 1.0,
        neighbours: bool = False,
        auto_exposure: bool = False,
        selected: int | None = None,
    ) -> None:
        """Replace the whole scene at once (a session file); a failing observer undoes it.

        ``max_lights`` is the scene's own choice: :attr:`auto_lights` ends.
        """
        if display.lmax > _max_lmax(meshes):
            raise ValueError(
                f"lmax {display.lmax} exceeds what the meshes hold ({_max_lmax(meshes)})"
            )
        if not 0 <= int(max_lights) <= MAX_LIGHTS:
            raise ValueError(f"lights must be in [0, {MAX_LIGHTS}], got {max_lights}")
        if selected is not None and not 0 <= selected < len(meshes):
            raise ValueError(f"no mesh {selected}; the scene has {len(meshes)}")
        names = (
            "environment display env_angles max_lights auto_lights lamps lamp_strength "
            "neighbours auto_exposure meshes selected highlighted picked_vertex "
            "_light_cache _choice"
        ).split()
        old = {name: getattr(self, name) for name in names}

        def undo() -> None:
            for name, value in old.items():
                setattr(self, name, value)

        self.environment, self._light_cache, self._choice = environment, {}, None
        self.display, self.auto_exposure = display, bool(auto_exposure)
        self.env_angles = tuple(float(a) for a in env_angles)
        self.max_lights, self.neighbours = int(max_lights), bool(neighbours)
        self.auto_lights = False
        self.lamps, self.lamp_strength = tuple(lamps), float(lamp_strength)
        self.meshes, self.selected = list(meshes), selected
        self.highlighted, self.picked_vertex = False, None
        e = self.events
        self._transaction(undo, e.environment, e.display, e.light, e.meshes, e.lamp, e.selection)

    def _transaction(self, undo: Callable[[], None], *emits: Signal) -> None:
        """Emit ``emits``; if an observer fails, ``undo``, emit again and re-raise."""
        try:
            for signal in emits:
                signal.emit()
        except Exception:
            undo()
            for signal in emits:
                signal.emit()
            raise

    def set_environment(self, env: Environment) -> None:
        """Replace the environment (light, spectrum and sky follow).

        While :attr:`auto_exposure` holds, the exposure is metered from the new
        environment (a diffuse surface of the display's albedo to middle grey); while
        :attr:`auto_lights` holds, a dominant light makes the display the hybrid
        (:func:`~shvis.lighting.dominant.default_lights`; :attr:`lights_note` says what
        was found) and a map without one gets pure SH.
        """
        fields = ("environment", "_light_cache", "_choice", "display", "max_lights", "lights_note")
        old = tuple(getattr(self, name) for name in fields)

        def undo() -> None:
            for name, value in zip(fields, old, strict=True):
                setattr(self, name, value)

        self.environment = env
        self._light_cache = {}
        self._choice = None
        emits = [self.events.environment, self.events.light]
        if self.auto_lights:
            choice = default_lights(env, MAX_LIGHTS)
            self.max_lights, self.lights_note = choice.count, choice.message()
        if self.auto_exposure:
            stops = round(auto_exposure(env.project(2), self.display.albedo), 2)
            if stops != self.display.exposure:
                self.display = self.display.replace(exposure=stops)
                emits.append(self.events.display)
        self._transaction(undo, *emits)

    def set_lamps(self, lamps, strength: float | None = None) -> None:
        """Place the near lamps (``()``: none); ``strength``: the weighting exponent."""
        lamps = tuple(lamps)
        for lamp in lamps:
            if not isinstance(lamp, NearLight):
                raise ValueError(f"a lamp must be a SphereLight or RectLight, got {lamp!r}")
        if strength is not None and not (np.isfinite(strength) and strength >= 0):
            raise ValueError(f"lamp strength must be >= 0, got {strength}")
        old = (self.lamps, self.lamp_strength)

        def undo() -> None:
            self.lamps, self.lamp_strength = old

        self.lamps = lamps
        if strength is not None:
            self.lamp_strength = float(strength)
        self._transaction(undo, self.events.lamp)

    def set_max_lights(self, count: int) -> None:
        """Take up to ``count`` lights out of the map (0: pure SH): the user's choice.

        It ends :attr:`auto_lights`: later maps keep it.
        """
        count = int(count)
        if not 0 <= count <= MAX_LIGHTS:
            raise ValueError(f"lights must be in [0, {MAX_LIGHTS}], got {count}")
        if count == self.max_lights and not self.auto_lights:
            return
        old = (self.max_lights, self.auto_lights)

        def undo() -> None:
            self.max_lights, self.auto_lights = old

        self.max_lights, self.auto_lights = count, False
        self._transaction(undo, self.events.light)

    def set_reference(self, index: int, reference: ReferenceIrradiance) -> None:
        """Keep ``reference`` for mesh ``index`` at the current orientation (the error view)."""
        self._check_index(index)
        if len(reference.vertices) != self.meshes[index].baked.n_points:
            raise ValueError(
                f"the reference covers {len(reference.vertices)} vertices, mesh {index} has "
                f"{self.meshes[index].baked.n_points}"
            )
        self._references[id(self.meshes[index].baked)] = (self.reference_key(index), reference)
        self.events.display.emit()

    def set_lmax(self, lmax: int) -> None:
        """Bands used for shading, clamped to ``[0, max_lmax]``."""
        self.set_display(lmax=int(np.clip(lmax, 0, self.max_lmax)))

    def set_env_angles(self, yaw: float, pitch: float, roll: float) -> None:
        """Environment rotation in degrees."""
        old = self.env_angles
        self.env_angles = (float(yaw), float(pitch), float(roll))
        self._transaction(lambda: setattr(self, "env_angles", old), self.events.light)

    def set_display(self, **changes) -> None:
        """Change :class:`~shvis.shading.display.DisplayState` fields; bad values raise first.

        ``lmax`` is clamped to what every mesh holds (ValueError above it); a band or
        coefficient mode that no longer exists at a lower lmax falls back to ``sh_ao``.
        Setting ``exposure`` ends :attr:`auto_exposure`.
        """
        if "lmax" in changes:
            lmax = int(changes["lmax"])
            if not 0 <= lmax <= self.max_lmax:
                raise ValueError(f"lmax must be in [0, {self.max_lmax}] here, got {lmax}")
            mode = changes.get("mode", self.display.mode)
            if not mode_fits(mode, lmax) and "mode" not in changes:
                changes["mode"] = "sh_ao"
        new = self.display.replace(**changes)
        if "exposure" in changes:
            self.auto_exposure = False
        if new == self.display:
            return
        old = self.display
        self.display = new
        emits = [self.events.display]
        if new.lmax != old.lmax:
            emits.append(self.events.light)
        self._transaction(lambda: setattr(self, "display", old), *emits)

    def _set_meshes(self, meshes: list[MeshEntry], selected: int | None) -> None:
        """Swap the mesh list (lmax lowered to what it holds) as one transaction."""
        old = (self.meshes, self.selected, self.highlighted, self.display, self.picked_vertex)

        def undo() -> None:
            (self.meshes, self.selected, self.highlighted, self.display, self.picked_vertex) = old

        limit = _max_lmax(meshes)
        display = self.display
        if display.lmax > limit:
            mode = display.mode if mode_fits(display.mode, limit) else "sh_ao"
            display = display.replace(lmax=limit, mode=mode)
        self.meshes, self.selected, self.highlighted = meshes, selected, False
        self.picked_vertex = None
        emits = [self.events.meshes]
        if display != self.display:
            self.display = display
            emits = [self.events.display, self.events.light, *emits]
        self._transaction(undo, *emits)

    def add_mesh(self, entry: MeshEntry) -> None:
        """Add a baked mesh (selected; no box until picked); lmax drops to its bake's."""
        self._set_meshes([*self.meshes, entry], len(self.meshes))

    def replace_mesh(self, index: int, entry: MeshEntry) -> None:
        """Swap a mesh for a re-baked version."""
        self._check_index(index)
        meshes = list(self.meshes)
        entry.rotation = meshes[index].rotation
        entry.load_options = entry.load_options or meshes[index].load_options
        meshes[index] = entry
        self._set_meshes(meshes, index)

    def remove_mesh(self, index: int) -> None:
        """Take a mesh out of the scene."""
        self._check_index(index)
        meshes = [m for i, m in enumerate(self.meshes) if i != index]
        self._set_meshes(meshes, (len(meshes) - 1) if meshes else None)

    def _check_index(self, index: int) -> None:
        if not 0 <= index < len(self.meshes):
            raise ValueError(f"no mesh {index}; the scene has {len(self.meshes)}")

    def set_selected(self, index: int | None, vertex: int | None = None) -> None:
        """Select a mesh (by index, None: nothing) and optionally one of its vertices."""
        if index is not None and not 0 <= index < len(self.meshes):
            raise ValueError(f"no mesh {index}; the scene has {len(self.meshes)}")
        self.selected, self.picked_vertex = index, vertex
        self.highlighted = index is not None
        self.events.selection.emit()

    def set_visible(self, index: int, visible: bool) -> None:
        """Show or hide mesh ``index`` (it stays in the scene and keeps its bake)."""
        self._check_index(index)
        entry = self.meshes[index]
        old = entry.visible
        entry.visible = bool(visible)
        self._transaction(lambda: setattr(entry, "visible", old), self.events.visibility)

    def set_materials(self, index: int, materials: dict[int, Material]) -> None:
        """Give mesh ``index``'s parts mirror layers (``{}``: all diffuse)."""
        self._check_index(index)
        for part, material in materials.items():
            if not isinstance(material, Material):
                raise ValueError(f"part {part}: a Material is needed, got {material!r}")
        entry = self.meshes[index]
        old = entry.materials
        entry.materials = dict(materials)
        self._transaction(lambda: setattr(entry, "materials", old), self.events.light)

    def set_pose(self, index: int, angle_deg: float) -> None:
        """Pose mesh ``index``'s keyframed part at ``angle_deg`` (its bake follows)."""
        self._check_index(index)
        entry = self.meshes[index]
        if entry.keyframes is None:
            raise ValueError(f"mesh {entry.name} has no keyframes to pose")
        old = (entry.pose, entry.baked)
        entry.pose = float(angle_deg)
        entry.baked = entry.keyframes.at(entry.pose)

        def undo() -> None:
            entry.pose, entry.baked = old

        self._transaction(undo, self.events.pose)

    def set_mesh_rotation(self, index: int, R: np.ndarray) -> None:
        """Record that mesh ``index`` was turned by ``R`` (its light follows)."""
        self.set_mesh_placement(index, rotation=R)

    def set_mesh_translation(self, index: int, t) -> None:
        """Record that mesh ``index``'s origin was moved to ``t`` (world units)."""
        self.set_mesh_placement(index, translation=t)

    def set_mesh_placement(self, index: int, rotation=None, translation=None) -> None:
        """Turn and/or move mesh ``index`` at once (None keeps a part): one light change."""
        self._check_index(index)
        entry = self.meshes[index]
        old = (entry.rotation, entry.translation)
        new_r = old[0] if rotation is None else np.asarray(rotation, dtype=np.float64)
        new_t = old[1] if translation is None else np.asarray(translation, float).reshape(3)
        if not np.all(np.isfinite(new_t)):
            raise ValueError(f"translation must be finite, got {new_t}")

        def undo() -> None:
            entry.rotation, entry.translation = old

        entry.rotation, entry.translation = new_r, new_t
        self._transaction(undo, self.events.light)

    def set_neighbours(self, on: bool) -> None:
        """Let the visible meshes light each other (cube maps from each one's origin)."""
        old = self.neighbours
        self.neighbours = bool(on)
        self._transaction(lambda: setattr(self, "neighbours", old), self.events.light)

    def light_rotation(self) -> np.ndarray:
        """The rotation the selected mesh's light goes through: ``R_obj^T R_env``."""
        entry = self.selected_mesh()
        r_obj = entry.rotation if entry is not None else np.eye(3)
        return r_obj.T @ self.env_rotation()

    def selected_mesh(self) -> MeshEntry | None:
        """The selected mesh, if any."""
        if self.selected is None or not self.meshes:
            return None
        return self.meshes[self.selected]


def _max_lmax(meshes: list[MeshEntry]) -> int:
    return min((m.lmax for m in meshes), default=DEFAULT_MAX_LMAX)
