"""Lights' shadows that follow a turn at once and converge to the full trace in the background.

Turning the lights relative to a mesh (the object's rotation, the map's yaw and pitch)
changes every vertex's cosine visibility ``C_kc`` (:mod:`shvis.bake.light_visibility`), and
tracing it again takes most of a second at 200k vertices. :class:`ProgressiveShadows`
answers a turn at once with an estimate and traces the exact values on a background
thread, a chunk of vertices at a time:

* a vertex not yet traced for the current lights shows ``ratio_kc * max(0, n . m_kc)``:
  ``m_kc = sum_t w^c_t d_t`` is light k's mean direction in channel c weighted by its
  texels' shares (``max(0, n . m_kc)`` is exactly its unshadowed cosine wherever no texel
  is below the horizon of ``n``, and never more than it), and ``ratio_kc`` in [0, 1] is
  the vertex's unblocked share ``C_kc / max(0, n . m_kc)`` from its latest trace under
  whatever lights it was traced (the bake's AO while it never faced one). So a shown value
  lies between 0 and the unshadowed one, and a shadow stays on the object until traced;
* a chunk traced for the current lights replaces its vertices' values by the exact ones
  when :meth:`ProgressiveShadows.poll` takes it in (on the caller's thread). Once every
  chunk is in, :attr:`~ProgressiveShadows.converged` holds and the values are bit for bit
  those of :func:`~shvis.bake.light_visibility.light_visibility`: the same
  :class:`~shvis.bake.light_visibility.ShadowTracer`, whose numbers do not depend on the
  chunks;
* a new turn moves the target: the worker finishes the chunk it is tracing (which still
  refreshes those vertices' ratios) and starts the cycle of chunks again from the first,
  now for the new lights. During a drag the first chunks -- where the shadows are, below
  -- are refreshed again and again; when the turning stops, one cycle later every vertex
  is exact.

The chunks follow the bake's AO: the vertices some bake ray found blocked (AO < 1) first,
then the rest, each in vertex order -- the shadows are near what the bake saw occluded, so
the picture is close early. A change that is not a turn (another number of lights, another
brightness or size) is traced at once, in full, as is everything with ``background=False``.
"""

from __future__ import annotations

import threading
from collections.abc import Sequence

import numpy as np
import pyvista as pv

from shvis.bake.light_visibility import ShadowTracer, light_key
from shvis.lighting.lights import BASE_SHADOW_RAYS, DirectionalLight

#: Chunks of vertices one cycle of the background trace is cut into.
CHUNKS = 16
#: Threads the background trace's Embree queries run on: one -- the UI thread turns and
#: renders on the other core of a 2-core machine (two tracing threads made a turn slower
#: than the 30 ms it is meant to take there, and converged no sooner under load).
TRACE_THREADS = 1


class ProgressiveShadows:
    """Cosine visibility of one mesh's lights, shown at once on a turn, exact once converged.

    ``ao`` (N,): the bake's AO, the first guess of a vertex's unblocked share and the
    chunks' order (None: 1 everywhere, vertex order); ``samples``, ``offset``: as
    :func:`~shvis.bake.light_visibility.light_visibility`; ``chunks``: pieces of one cycle;
    ``background``: False traces every change at once (always exact).
    """

    def __init__(
        self,
        mesh: pv.PolyData,
        ao: np.ndarray | None = None,
        samples: int = BASE_SHADOW_RAYS,
        offset: float = 1e-4,
        chunks: int = CHUNKS,
        background: bool = True,
        threads: int = TRACE_THREADS,
    ) -> None:
        n = mesh.n_points
        if chunks < 1:
            raise ValueError(f"chunks must be >= 1, got {chunks}")
        prior = np.ones(n) if ao is None else np.clip(np.asarray(ao, dtype=np.float64), 0, 1)
        if prior.shape != (n,):
            raise ValueError(f"ao must hold one value per vertex ({n}), got {prior.shape}")
        self.mesh, self.background = mesh, background
        self._samples, self._offset, self._threads = samples, offset, threads
        self._prior = prior
        order = np.argsort(prior >= 1.0, kind="stable")
        self._chunks = [c for c in np.array_split(order, min(chunks, max(n, 1))) if len(c)]
        normals = np.asarray(mesh.point_data["Normals"], dtype=np.float64)
        self._axes = np.ascontiguousarray(normals.T)  # (3, N): x, y, z rows
        self._tracer: ShadowTracer | None = None
        self._lights: tuple[DirectionalLight, ...] | None = None
        self._key: tuple | None = None
        self._cosine = np.zeros((n, 0, 3))  # max(0, n . m_kc) of the current lights
        self._ratio = np.zeros((n, 0, 3))
        self._exact = np.ones(len(self._chunks), dtype=bool)  # chunk exact for the lights
        #: (N, K, 3) the values shown for the current lights (exact once :attr:`converged`).
        self.shown = np.zeros((n, 0, 3))
        #: Full traces made at once (not turns), for tests and benchmarks.
        self.full_traces = 0
        # shared with the worker, under the condition's lock
        self._cond = threading.Condition()
        self._generation = 0
        self._target: tuple[DirectionalLight, ...] = ()
        self._left = 0  # chunks the worker still owes the current generation
        self._cursor = 0
        self._results: list[tuple[int, int, np.ndarray, np.ndarray]] = []
        self._error: BaseException | None = None
        self._stop = False
        self._thread: threading.Thread | None = None

    # ------------------------------------------------------------------ queries
    @property
    def converged(self) -> bool:
        """Whether :attr:`shown` is the full trace of the current lights."""
        return bool(self._exact.all())

    @property
    def exact_fraction(self) -> float:
        """Share of the vertices whose shown value is exact for the current lights."""
        sizes = np.array([len(c) for c in self._chunks])
        return float(sizes[self._exact].sum() / max(sizes.sum(), 1))

    # ------------------------------------------------------------------ changes
    def show(self, lights: Sequence[DirectionalLight]) -> np.ndarray:
        """(N, K, 3) the visibility to show for ``lights`` (object frame) now.

        The same lights as last time: what is shown (nothing traced). Turned lights (same
        number, brightness and size): the estimate of the module docstring, the exact
        values coming in through :meth:`poll`. Anything else: the full trace, at once.
        """
        lights = tuple(lights)
        key = tuple(light_key(light) for light in lights)
        if key == self._key:
            return self.shown
        if not (self.background and self._lights and _turned(self._lights, lights)):
            return self._trace_now(lights, key)
        with self._cond:
            self._generation += 1
            self._target, self._left, self._cursor = lights, len(self._chunks), 0
            self._cond.notify_all()
        self._lights, self._key = lights, key
        self._exact[:] = False
        self._cosine = _mean_cosine(self._axes, lights)
        self.shown = self._cosine * self._ratio
        self._start_worker()
        return self.shown

    def poll(self) -> bool:
        """Take in the chunks the worker traced; True when :attr:`shown` changed.

        Raises what the worker raised.
        """
        with self._cond:
            results, self._results = self._results, []
            error, self._error = self._error, None
        if error is not None:
            raise RuntimeError("the background shadow trace failed") from error
        changed = False
        for generation, index, traced, cosine in results:
            if traced.shape[1] != self._ratio.shape[1]:
                continue  # traced for lights of another count: nothing to learn
            ids = self._chunks[index]
            self._ratio[ids] = _ratios(traced, cosine, self._ratio[ids])
            if not changed:
                self.shown, changed = self.shown.copy(), True  # a new value, not an edit
            if generation == self._generation and not self._exact[index]:
                self.shown[ids], self._exact[index] = traced, True
            elif not self._exact[index]:
                self.shown[ids] = self._cosine[ids] * self._ratio[ids]
        return changed

    def finish(self) -> np.ndarray:
        """Wait for the background trace of the current lights; returns the exact values."""
        while not self.converged:
            with self._cond:
                if not self._results and self._error is None:
                    self._cond.wait(timeout=1.0)
            self.poll()
        return self.shown

    def close(self) -> None:
        """Stop the worker and release the Embree scene."""
        with self._cond:
            self._stop = True
            self._cond.notify_all()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        if self._tracer is not None:
            self._tracer.close()
            self._tracer = None

    # ------------------------------------------------------------------ internals
    def _trace(self) -> ShadowTracer:
        if self._tracer is None:
            self._tracer = ShadowTracer(self.mesh, self._samples, self._offset, self._threads)
        return self._tracer

    def _trace_now(self, lights: tuple[DirectionalLight, ...], key: tuple) -> np.ndarray:
        """Every vertex traced for ``lights`` on this thread; the worker's target dropped."""
        with self._cond:
            self._generation += 1
            self._target, self._left = (), 0
        n = self.mesh.n_points
        traced = self._trace().trace(lights, np.arange(n)) if lights else np.zeros((n, 0, 3))
        self._cosine = _mean_cosine(self._axes, lights)
        before = self._ratio if self._ratio.shape == traced.shape else self._prior_ratio(lights)
        self._ratio = _ratios(traced, self._cosine, before)
        self._lights, self._key = lights, key
        self._exact[:] = True
        self.shown = traced
        self.full_traces += bool(lights)
        return self.shown

    def _prior_ratio(self, lights: Sequence[DirectionalLight]) -> np.ndarray:
        """The bake's AO as every light's and channel's unblocked share (N, K, 3)."""
        return np.repeat(self._prior[:, None, None], len(lights), axis=1).repeat(3, axis=2)

    def _start_worker(self) -> None:
        if self._thread is None:
            self._trace()  # the scene is built here, not on the worker
            self._thread = threading.Thread(target=self._work, name="shvis-shadows", daemon=True)
            self._thread.start()

    def _work(self) -> None:
        """The background loop: one chunk at a time, in order, for the latest lights."""
        while True:
            with self._cond:
                while not self._stop and self._left == 0:
                    self._cond.wait()
                if self._stop:
                    return
                generation, lights, index = self._generation, self._target, self._cursor
                self._cursor += 1
                self._left -= 1
            ids = self._chunks[index]
            try:
                traced = self._tracer.trace(lights, ids)
                cosine = _mean_cosine(self._axes[:, ids], lights)
            except BaseException as exc:  # handed to the caller's thread by poll()
                with self._cond:
                    self._error, self._left = exc, 0
                    self._cond.notify_all()
                continue
            with self._cond:
                self._results.append((generation, index, traced, cosine))
                self._cond.notify_all()


def _turned(before: Sequence[DirectionalLight], after: Sequence[DirectionalLight]) -> bool:
    """Whether ``after`` are ``before`` turned: as many, each as bright and as wide."""
    return len(before) == len(after) and all(
        a.radius == b.radius
        and np.array_equal(a.irradiance, b.irradiance)
        and a.lobes.shape == b.lobes.shape
        for a, b in zip(before, after, strict=True)
    )


def _mean_cosine(axes: np.ndarray, lights: Sequence[DirectionalLight]) -> np.ndarray:
    """``max(0, n . m_kc)`` (V, K, 3), ``m_kc`` light k's texel-weighted mean direction.

    ``axes`` (3, V): the normals' x, y and z rows (three multiply-adds per value, no BLAS:
    its threads would take the cores the background trace runs on).
    """
    out = np.empty((axes.shape[1], len(lights), 3))
    for k, light in enumerate(lights):
        for c, mean in enumerate(light.lobes.sum(axis=1)):  # per channel: sum_t w^c_t d_t
            dot = axes[0] * mean[0]
            dot += axes[1] * mean[1]
            dot += axes[2] * mean[2]
            out[:, k, c] = np.maximum(dot, 0.0, out=dot)
    return out


def _ratios(traced: np.ndarray, cosine: np.ndarray, before: np.ndarray) -> np.ndarray:
    """The unblocked share ``traced / cosine`` in [0, 1]; ``before`` where cosine is 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(cosine > 0, np.clip(traced / cosine, 0.0, 1.0), before)
