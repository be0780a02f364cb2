"""The workbench's state, free of Qt: environment, light, display settings, meshes.

Panels and the 3-D view connect to :attr:`SceneModel.events` (psygnal, as napari does)
and change state only through the setters here. Units: exposure in stops, rotation
angles in degrees (``R_env = Ry(yaw) Rx(pitch) Rz(roll)``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pyvista as pv
from psygnal import Signal, SignalGroup

from shvis.lighting import Environment
from shvis.lighting.bands import LmaxChoice, choose_lmax
from shvis.lighting.tonemap import OPERATORS
from shvis.render.sh_actor import parse_mode
from shvis.sh.conventions import lmax_of


class SceneEvents(SignalGroup):
    """Events of :class:`SceneModel`; each carries no payload (read the model)."""

    environment = Signal()  # a new environment (and so new light)
    light = Signal()  # the light coefficients changed (rotation, lmax)
    display = Signal()  # exposure, gamma, operator, mode, scale, AO strength
    meshes = Signal()  # a mesh was added, replaced or removed
    selection = Signal()


@dataclass
class MeshEntry:
    """One baked mesh in the scene."""

    name: str
    baked: pv.PolyData
    source: str | None = None
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))  # object -> world

    @property
    def lmax(self) -> int:
        """Band limit of the bake."""
        return lmax_of(self.baked.point_data["sh_transfer"].shape[1])


@dataclass
class Display:
    """Display settings shared by every SH mesh and the skybox."""

    mode: str = "sh_ao"
    exposure: float = 0.0
    gamma: float | None = None
    operator: str = "reinhard"
    sh_scale: float = 1.0
    ao_exponent: float | None = None  # None: 1 for unshadowed bakes, 0 otherwise
    bent_normals: bool = False  # glyphs of the bent normals in the main view


@dataclass
class SceneModel:
    """Everything the workbench shows."""

    environment: Environment | None = None
    lmax: int = 4
    env_angles: tuple[float, float, float] = (0.0, 0.0, 0.0)
    display: Display = field(default_factory=Display)
    meshes: list[MeshEntry] = field(default_factory=list)
    selected: int | None = None
    picked_vertex: int | None = None  # a vertex of the selected mesh (its bake rays)
    highlighted: bool = False  # draw the selection's bounding box (after a pick)

    def __post_init__(self) -> None:
        self.events = SceneEvents()
        self._light_cache: dict[tuple, np.ndarray] = {}
        self._choice: LmaxChoice | None = None

    # ------------------------------------------------------------------ queries
    @property
    def max_lmax(self) -> int:
        """The largest lmax every mesh was baked with (the live lmax cannot exceed it)."""
        return min((m.lmax for m in self.meshes), default=10)

    def env_rotation(self) -> np.ndarray:
        """``R_env`` from the yaw, pitch, roll angles (degrees)."""
        from shvis.render.scene import euler_yaw_pitch_roll

        return euler_yaw_pitch_roll(*self.env_angles)

    def oriented_environment(self) -> Environment:
        """The environment with the current rotation applied."""
        if self.environment is None:
            raise ValueError("no environment loaded")
        return self.environment.rotated(self.env_rotation())

    def light(self) -> np.ndarray:
        """World-frame light coefficients (n^2, 3) at the current lmax and rotation."""
        if self.environment is None:
            raise ValueError("no environment loaded")
        key = (id(self.environment), self.lmax)
        if key not in self._light_cache:
            self._light_cache = {key: self.environment.project(self.lmax)}
        from shvis.sh import rotate

        return rotate(self._light_cache[key], self.env_rotation())

    def band_choice(self) -> LmaxChoice:
        """``choose_lmax`` of the current environment for irradiance at 1 % (cached)."""
        if self._choice is None and self.environment is not None:
            self._choice = choose_lmax(self.environment, "irradiance", 0.01, lmax_max=8)
        return self._choice

    # ------------------------------------------------------------------ changes
    def set_environment(self, env: Environment) -> None:
        """Replace the environment (light, spectrum and sky follow)."""
        self.environment = env
        self._light_cache = {}
        self._choice = None
        self.events.environment.emit()
        self.events.light.emit()

    def set_lmax(self, lmax: int) -> None:
        """Bands used for shading, clamped to ``[0, max_lmax]``."""
        lmax = int(np.clip(lmax, 0, self.max_lmax))
        if lmax != self.lmax:
            self.lmax = lmax
            if not _mode_fits(self.display.mode, lmax):
                self.display.mode = "sh_ao"
                self.events.display.emit()
            self.events.light.emit()

    def set_env_angles(self, yaw: float, pitch: float, roll: float) -> None:
        """Environment rotation in degrees."""
        self.env_angles = (float(yaw), float(pitch), float(roll))
        self.events.light.emit()

    def set_display(self, **changes) -> None:
        """Change display fields (``mode``, ``exposure``, ``gamma``, ``operator``, ...)."""
        for key, value in changes.items():
            if not hasattr(self.display, key):
                raise ValueError(f"unknown display setting {key!r}")
            if key == "mode":
                parse_mode(value, self.lmax)
            if key == "operator" and value not in OPERATORS:
                raise ValueError(f"unknown tonemap operator {value!r}")
            setattr(self.display, key, value)
        self.events.display.emit()

    def add_mesh(self, entry: MeshEntry) -> None:
        """Add a baked mesh; the live lmax drops to what it was baked with if needed."""
        self.meshes.append(entry)
        self.selected = len(self.meshes) - 1  # panels show it; no box until picked
        self.highlighted = False
        if self.lmax > self.max_lmax:
            self.lmax = self.max_lmax
            self.events.light.emit()
        self.events.meshes.emit()

    def replace_mesh(self, index: int, entry: MeshEntry) -> None:
        """Swap a mesh for a re-baked version."""
        self.meshes[index] = entry
        if self.lmax > self.max_lmax:
            self.lmax = self.max_lmax
            self.events.light.emit()
        self.events.meshes.emit()

    def set_selected(self, index: int | None, vertex: int | None = None) -> None:
        """Select a mesh (by index, None: nothing) and optionally one of its vertices."""
        if index is not None and not 0 <= index < len(self.meshes):
            raise ValueError(f"no mesh {index}; the scene has {len(self.meshes)}")
        self.selected, self.picked_vertex = index, vertex
        self.highlighted = index is not None
        self.events.selection.emit()

    def set_mesh_rotation(self, index: int, R: np.ndarray) -> None:
        """Record that mesh ``index`` was turned by ``R`` (its light follows)."""
        self.meshes[index].rotation = np.asarray(R, dtype=np.float64)
        self.events.light.emit()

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


def _mode_fits(mode: str, lmax: int) -> bool:
    try:
        parse_mode(mode, lmax)
    except ValueError:
        return False
    return True
