"""What determines a bake: :class:`BakeSettings`, its vocabularies (enums) and its limits.

The enums here (and their value tuples) are the one list of each kind: the CLI's
``choices``, the GUI's combo
boxes and the help texts are built from them.

Bake modes (see :mod:`shvis.bake.transfer` for the estimators):

``"unshadowed"``      closed-form clamped-cosine transfer, no rays (AO = 1).
``"unshadowed+ao"``   the same transfer, plus ray-traced AO and bent normals (thesis 2.3.2:
                      unshadowed SH modulated by AO at display time, ``AO^1``).
``"shadowed"``        visibility inside T (and AO, bent normals) from one ray pass.
``"interreflected"``  the shadowed pass plus diffuse bounces (Sloan et al. 2002).

Estimators of a traced bake (see :mod:`shvis.bake.traced`):

``"complement"``  the closed-form unshadowed result minus the plain estimate of what the
                  blocked rays remove (the visibility's complement as a control variate):
                  an unblocked vertex is exactly its closed form.
``"plain"``       the visibility-weighted ray sums (bakes written before the estimator was
                  stored are plain).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from shvis.sh import n_coeffs
from shvis.sh.conventions import check_lmax


class BakeMode(StrEnum):
    """What a bake computes (string values: the CLI's, JSON's and ``.vtp`` files' spelling)."""

    UNSHADOWED = "unshadowed"
    UNSHADOWED_AO = "unshadowed+ao"
    SHADOWED = "shadowed"
    INTERREFLECTED = "interreflected"


class Scheme(StrEnum):
    """The cosine ray pattern a traced bake turns about each normal."""

    STRATIFIED = "stratified"
    FIBONACCI = "fibonacci"


class Estimator(StrEnum):
    """How a traced bake turns its rays' visibility into transfer, AO and bent normals."""

    COMPLEMENT = "complement"
    PLAIN = "plain"


MODES: tuple[str, ...] = tuple(m.value for m in BakeMode)
TRACED_MODES: tuple[str, ...] = (
    BakeMode.UNSHADOWED_AO.value,
    BakeMode.SHADOWED.value,
    BakeMode.INTERREFLECTED.value,
)
SCHEMES: tuple[str, ...] = tuple(s.value for s in Scheme)
ESTIMATORS: tuple[str, ...] = tuple(e.value for e in Estimator)

#: Most rays per vertex a traced bake casts.
MAX_RAYS = 1 << 20

#: Largest transfer a bake may write: ``vertices x (lmax+1)^2`` float32 values.
MAX_TRANSFER_BYTES = 2 << 30

#: Largest per-vertex SH work of a traced bake: ``rays x (lmax+1)^2`` multiply-adds (the
#: visibility times the pattern's basis table, whose size this is too). lmax 10 at 1024
#: rays is 124k; lmax 40 at 4096 rays (6.9M: minutes for the demo mesh) is refused.
MAX_RAY_COEFFS = 1 << 22


@dataclass(frozen=True)
class BakeSettings:
    """Everything that determines a bake's result (stored in the output's field data).

    ``rays`` is the exact number of rays per vertex; ``scheme`` the pattern turned about
    each normal -- spherical Fibonacci by default: lower error than stratified at every ray
    count for the same cost (``shvis bench bake``, ``bake_speed_accuracy.png``);
    ``offset`` is in units of the bounding-box diagonal; ``estimator`` how the rays'
    visibility becomes the result (:class:`Estimator`) -- the complement by default: the
    same rays, an exact unblocked vertex and less noise where a few rays are blocked
    (``shvis bench bake``, ``bake_estimators.png``).
    """

    lmax: int = 4
    mode: str = "shadowed"
    rays: int = 256
    seed: int = 0
    scheme: str = "fibonacci"
    offset: float = 1e-4
    bounces: int = 1
    albedo: float = 0.8
    estimator: str = "complement"

    @property
    def traced(self) -> bool:
        """Whether the bake casts rays."""
        return self.mode in TRACED_MODES

    def validate(self, n_vertices: int | None = None) -> BakeSettings:
        """Return self, or raise ``ValueError`` saying which setting is wrong.

        With ``n_vertices`` the size limits are checked too (see :func:`check_bake_size`).
        """
        check_lmax(self.lmax)
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)}, got {self.mode!r}")
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {', '.join(SCHEMES)}, got {self.scheme!r}")
        if self.estimator not in ESTIMATORS:
            raise ValueError(
                f"estimator must be one of {', '.join(ESTIMATORS)}, got {self.estimator!r}"
            )
        if self.traced and not 1 <= self.rays <= MAX_RAYS:
            raise ValueError(f"rays must be in [1, {MAX_RAYS}], got {self.rays}")
        if not 0 < self.offset < 0.1:
            raise ValueError(
                f"offset must be in (0, 0.1) of the bounding-box diagonal, got {self.offset}"
            )
        if self.mode == "interreflected" and not (1 <= self.bounces <= 8 and 0 <= self.albedo < 1):
            raise ValueError(
                f"interreflection needs 1..8 bounces and albedo in [0, 1), got "
                f"{self.bounces} and {self.albedo}"
            )
        if n_vertices is not None:
            check_bake_size(self, n_vertices)
        return self


def check_bake_size(settings: BakeSettings, n_vertices: int) -> None:
    """Refuse bakes whose output or per-vertex work exceeds what this tool is sized for.

    The message carries the estimate: coefficients per vertex, bytes written, and the
    per-vertex basis work of a traced bake.
    """
    n = n_coeffs(settings.lmax)
    size = n_vertices * n * 4
    if size > MAX_TRANSFER_BYTES:
        raise ValueError(
            f"lmax {settings.lmax} needs {n} coefficients per vertex = {size / 1e6:.0f} MB "
            f"for {n_vertices} vertices; the limit here is {MAX_TRANSFER_BYTES / 1e6:.0f} MB "
            f"(lmax <= {max_lmax_for_bytes(n_vertices)} for this mesh)"
        )
    if settings.mode in ("shadowed", "interreflected") and settings.rays * n > MAX_RAY_COEFFS:
        limit = int(np.sqrt(MAX_RAY_COEFFS / settings.rays)) - 1
        raise ValueError(
            f"lmax {settings.lmax} with {settings.rays} rays needs {settings.rays * n} SH "
            f"multiply-adds per vertex; the limit here is {MAX_RAY_COEFFS} (lmax <= {limit} at "
            f"{settings.rays} rays): more bands need more rays, and both cost time linearly"
        )


def max_lmax_for_bytes(n_vertices: int) -> int:
    """The largest lmax whose float32 transfer of ``n_vertices`` fits the byte limit."""
    per_vertex = MAX_TRANSFER_BYTES / (4 * max(1, n_vertices))
    return max(0, int(np.sqrt(per_vertex)) - 1)
