"""The browser's controls as model fields: one trame state key each, read and written.

Each control reads its value from a :class:`~shvis.app.model.SceneModel` and writes it
back only through the model's setters, so the web page and the Qt window change the scene
the same way (and refuse the same bad values, with the model's ``ValueError``). Units:
exposure in stops, yaw and pitch in degrees (``R_env = Ry(yaw) Rx(pitch) Rz(roll)``).
"""

from __future__ import annotations

from shvis.app.model import MAX_LIGHTS, SceneModel
from shvis.shading.display import PLAIN_MODES, DisplayKind

#: The trame state keys of the controls, in the order the page shows them.
KEYS = ("lmax", "mode", "exposure", "operator", "yaw", "pitch", "lights")
#: The slider ranges (min, max, step) of the continuous controls.
RANGES = {
    "exposure": (-10.0, 10.0, 0.1),
    "yaw": (-180.0, 180.0, 1.0),
    "pitch": (-90.0, 90.0, 1.0),
    "lights": (0, MAX_LIGHTS, 1),
}


def display_modes(model: SceneModel) -> list[str]:
    """The modes the page offers: the plain ones, then ``band:0 .. band:lmax``.

    ``error`` is left out: it needs a ray-traced reference, which the browser does not
    start (the Qt workbench runs it as a job).
    """
    plain = [m for m in PLAIN_MODES if m != DisplayKind.ERROR.value]
    return plain + [f"{DisplayKind.BAND.value}:{l}" for l in range(model.max_lmax + 1)]


def values(model: SceneModel) -> dict[str, object]:
    """The controls' values as the model holds them (what the page must show)."""
    yaw, pitch, _ = model.env_angles
    return {
        "lmax": model.lmax,
        "mode": model.display.mode,
        "exposure": round(float(model.display.exposure), 2),
        "operator": str(model.display.operator),
        "yaw": yaw,
        "pitch": pitch,
        "lights": model.max_lights,
    }


def apply(model: SceneModel, key: str, value) -> None:
    """Write control ``key``'s ``value`` into the model (ValueError on a bad value)."""
    if key == "lmax":
        model.set_lmax(int(value))
    elif key in ("mode", "operator"):
        model.set_display(**{key: str(value)})
    elif key == "exposure":
        model.set_display(exposure=float(value))
    elif key in ("yaw", "pitch"):
        yaw, pitch, roll = model.env_angles
        angles = {"yaw": yaw, "pitch": pitch, key: float(value)}
        model.set_env_angles(angles["yaw"], angles["pitch"], roll)
    elif key == "lights":
        model.set_max_lights(int(value))
    else:
        raise ValueError(f"no control {key!r}; the page has {', '.join(KEYS)}")


def summary(model: SceneModel) -> str:
    """One status line of the shown state (the page prints it under the view)."""
    v = values(model)
    return (
        f"lmax {v['lmax']} · {v['mode']} · {v['exposure']:+.2f} EV · {v['operator']} · "
        f"yaw {v['yaw']:.0f}° pitch {v['pitch']:.0f}° · {v['lights']} light(s)"
    )
