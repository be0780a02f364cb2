"""Draw the lat-long frame convention: the built-in sky with +-X, +-Y, +-Z marked.

Run: ``.venv/bin/python examples/latlong_frame.py [OUT.png]`` (default docs/latlong_frame.png).
The marks come from :func:`shvis.lighting.frames.latlong_pixel_coords`, the mapping the
library itself uses.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from shvis.lighting import synthetic  # noqa: E402
from shvis.lighting.frames import latlong_pixel_coords  # noqa: E402
from shvis.lighting.tonemap import tonemap  # noqa: E402

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/latlong_frame.png")
sky = synthetic.sun_sky(sun_direction=(1.0, 0.35, 0.0)) + synthetic.cap((0, 0, 1), 4, 40.0)
env = sky.to_environment(512)
h, w = env.data.shape[:2]
fig, ax = plt.subplots(figsize=(10, 5.6))
ax.imshow(tonemap(env.data, exposure=-1.0), extent=(-0.5, w - 0.5, h - 0.5, -0.5))
axes = {
    "+X": (1, 0, 0),
    "-X": (-1, 0, 0),
    "+Y": (0, 1, 0),
    "-Y": (0, -1, 0),
    "+Z": (0, 0, 1),
    "-Z": (0, 0, -1),
}
for label, d in axes.items():
    row, col = latlong_pixel_coords(np.array([d], float), h, w)
    r = float(np.clip(row[0], 12, h - 12))
    for c in {float(col[0]), float(col[0]) + w} if col[0] < 1 else {float(col[0])}:
        if c <= w:
            ax.plot(c, r, "o", color="yellow", ms=8, mec="black")
            ax.annotate(
                label,
                (c, r),
                xytext=(8, -8),
                textcoords="offset points",
                color="white",
                fontsize=13,
                weight="bold",
            )
ax.set_xticks(
    [0, w / 4, w / 2, 3 * w / 4, w], ["u=0\n-Z", "1/4\n+X", "1/2\n+Z", "3/4\n-X", "1\n-Z"]
)
ax.set_yticks([0, h / 2, h], ["theta=0 (+Y)", "horizon", "pi (-Y)"])
ax.set_title(
    "lat-long frame: d = (sin t sin 2 pi u, cos t, -sin t cos 2 pi u); sun at +X, small cap at +Z",
    fontsize=10,
)
fig.tight_layout()
out.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(out, dpi=90)
print(f"wrote {out}")
