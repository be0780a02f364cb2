"""The workbench's long work off the GUI thread: bakes, keyframe bakes, references, plans.

Contract: :class:`Jobs` decides from the model what to run and hands the work itself to
the Qt-free layers (:mod:`shvis.bake` bakes and keyframes,
:func:`shvis.accuracy.reference.placed_references` the references,
:func:`shvis.accuracy.plan.plan` the plan), run in a :class:`~shvis.app.task_job.TaskJob`
thread with a progress dialog (its Cancel stops a bake or a trace; a plan runs to its
end); each result is written back on the GUI thread through the model's setters. Every
job under way is in :attr:`Jobs.running`; :attr:`Jobs.finished` fires once per job,
however it ended. What goes wrong is reported through :attr:`Jobs.error` (a title and a
message) and :attr:`Jobs.warning`, never raised.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace

import pyvista as pv
from PyQt5.QtCore import QObject, pyqtSignal
from PyQt5.QtWidgets import QWidget

from shvis.accuracy.metric import Metric
from shvis.accuracy.plan import Plan, plan
from shvis.accuracy.reference import ReferenceIrradiance, placed_references
from shvis.accuracy.refine import refine_reference
from shvis.app.bake_job import BakeJob
from shvis.app.dialogs import BakeProgressDialog
from shvis.app.model import MAX_LIGHTS, MeshEntry, SceneModel
from shvis.app.task_job import TaskJob
from shvis.bake.keyframes import Hinge, KeyframeBake, bake_keyframes
from shvis.bake.settings import BakeSettings
from shvis.bake.traced import CancelFn, ProgressFn

#: What the workbench bakes a mesh with unless told otherwise: 256 spherical-Fibonacci
#: rays (at 128, sunny maps show speckle; Fibonacci has 0.55-0.6x stratified's noise).
GUI_BAKE = BakeSettings(rays=256, scheme="fibonacci")
#: Rays per vertex of the error view's reference (MIS; its noise is shown and taken out).
GUI_REFERENCE_RAYS = 512
#: The most rays a vertex's reference is refined to where its noise is not below half the
#: shown model's error (:func:`shvis.accuracy.refine.refine_reference`: one round, noise
#: halved there).
GUI_REFERENCE_MAX_RAYS = 2048


@dataclass(frozen=True)
class AutoTarget:
    """What the *Auto* button plans for (:func:`shvis.accuracy.plan.plan`'s target).

    ``tol``: the mean error by ``metric`` (a fraction); ``p99``: a bound on that metric's
    99th percentile, or None.
    """

    tol: float = 0.01
    metric: Metric = Metric.MEAN
    p99: float | None = None

    def describe(self) -> str:
        """E.g. ``1 % mean error`` or ``2 % vertex error, p99 10 %``."""
        text = f"{self.tol * 100:g} % {self.metric} error"
        return text if self.p99 is None else f"{text}, p99 {self.p99 * 100:g} %"


class Jobs(QObject):
    """Starts the workbench's jobs, each with its progress dialog over ``window``."""

    #: A job ended: succeeded, failed or cancelled (a bake's mesh is in the model by then).
    finished = pyqtSignal()
    #: Something went wrong: a title and a message for the user.
    error = pyqtSignal(str, str)
    #: A warning for the log (what loading a mesh said, a reference dropped).
    warning = pyqtSignal(str)
    #: The plan *Auto* chose, just before it is applied.
    planned = pyqtSignal(object)

    def __init__(self, model: SceneModel, window: QWidget) -> None:
        super().__init__(window)
        self.model = model
        self._window = window
        #: The jobs under way.
        self.running: list[TaskJob] = []
        #: The reference trace under way, if any.
        self.tracing: TaskJob | None = None
        #: What *Auto* plans for.
        self.auto_target = AutoTarget()

    def default_bake(self) -> BakeSettings:
        """:data:`GUI_BAKE` at the live band limit."""
        return replace(GUI_BAKE, lmax=self.model.lmax)

    def stop(self) -> None:
        """Cancel every job under way and wait for each to end."""
        for job in list(self.running):
            job.cancel()
            job.wait()

    def _show(self, job: TaskJob, dialog: BakeProgressDialog) -> None:
        """Keep ``job`` while it runs, show its dialog and start it."""
        job.finished.connect(lambda: self.running.remove(job) if job in self.running else None)
        self.running.append(job)
        dialog.show()
        job.start()

    def start_bake(
        self,
        mesh: pv.PolyData | Callable[[], pv.PolyData],
        name: str,
        settings: BakeSettings | None = None,
        source: str | None = None,
        replace: int | None = None,
        entry_options: dict | None = None,
    ) -> BakeJob:
        """Bake ``mesh`` (a PolyData, or a loader run in the job) with a progress dialog.

        The bake joins the scene as a new mesh, or in place of mesh ``replace``;
        ``entry_options``: more :class:`MeshEntry` fields (``translation``, ``materials``).
        """
        settings = (settings or self.default_bake()).validate()
        job = BakeJob(mesh, name, settings, self._window)
        dialog = BakeProgressDialog(job, name, self._window)
        job.warned.connect(self.warning)

        def done(baked: pv.PolyData) -> None:
            try:
                entry = MeshEntry(
                    name, baked, source, warnings=tuple(job.warnings), **(entry_options or {})
                )
                if replace is None:
                    self.model.add_mesh(entry)
                else:
                    self.model.replace_mesh(replace, entry)
            except Exception as exc:  # the model is as it was; say why
                self.error.emit("Cannot show the bake", f"{name}: {exc}")
            finally:
                self.finished.emit()

        job.succeeded.connect(done)
        job.failed.connect(
            lambda msg: self.error.emit(
                "Cannot open mesh" if job.stage == "load" else "Bake failed", msg
            )
        )
        job.failed.connect(lambda _: self.finished.emit())
        job.cancelled.connect(
            lambda: self.warning.emit(f"bake of {name} cancelled: nothing written, scene unchanged")
        )
        job.cancelled.connect(self.finished.emit)
        self._show(job, dialog)
        return job

    def start_task(
        self, work: Callable[[ProgressFn, CancelFn], object], name: str, verb: str
    ) -> TaskJob:
        """Run ``work(progress, cancel)`` off the GUI thread with a progress dialog."""
        job = TaskJob(work, name, self._window)
        dialog = BakeProgressDialog(job, name, self._window, verb=verb)
        job.failed.connect(lambda msg: self.error.emit(verb.split()[0], msg))
        job.cancelled.connect(lambda: self.warning.emit(f"{verb} {name} cancelled"))
        for signal in (job.succeeded, job.failed, job.cancelled):
            signal.connect(lambda *_: self.finished.emit())
        self._show(job, dialog)
        return job

    def start_keyframe_bake(
        self,
        mesh: pv.PolyData,
        part: int,
        hinge: Hinge,
        angles: Sequence[float],
        settings: BakeSettings,
        name: str,
        pose: float = 0.0,
    ) -> TaskJob:
        """Bake ``mesh`` at every ``angles`` of ``part`` about ``hinge`` off the GUI thread.

        The keyframed mesh joins the scene posed at ``pose`` (the pose slider moves it).
        """

        def work(progress: ProgressFn, cancel: CancelFn) -> KeyframeBake:
            return bake_keyframes(
                mesh, part, hinge, angles, progress=progress, cancel=cancel, **asdict(settings)
            )

        def done(keyframes: KeyframeBake) -> None:
            try:
                self.model.add_mesh(MeshEntry(name, None, keyframes=keyframes, pose=pose))
            except Exception as exc:  # the model is as it was; say why
                self.error.emit("Cannot show the bake", f"{name}: {exc}")

        job = self.start_task(work, name, "Baking keyframes of")
        job.succeeded.connect(done)
        return job

    def trace_reference(self, missing_only: bool = False) -> TaskJob | None:
        """Ray-trace every mesh's reference irradiance at the current orientation.

        The error view and the Accuracy panel compare with it; the lamps, if on, are in it.
        Then each is refined (up to :data:`GUI_REFERENCE_MAX_RAYS`) where its noise is not
        below half the error of the model the view shows now; progress counts vertices,
        then refinement rays, and Cancel stops either.
        With ``missing_only`` only meshes without a current reference are traced (None
        when there are none; the trace under way, if one is). A reference finished after
        the orientation changed is dropped as stale.
        """
        if self.model.environment is None or not self.model.meshes:
            self.error.emit("Reference", "open a mesh and an environment first")
            return None
        running = self.tracing if self.tracing is not None and self.tracing.isRunning() else None
        if missing_only and running is not None:
            return running  # the one under way traces them
        todo = self.model.unreferenced() if missing_only else list(range(len(self.model.meshes)))
        if not todo:
            return None
        env, lamps = self.model.oriented_environment(), self.model.lamps
        placements = [self.model.meshes[i].placement for i in todo]
        keys = [self.model.reference_key(i) for i in todo]
        estimates = self._shown_irradiance(todo)

        def work(progress: ProgressFn, cancel: CancelFn) -> list[ReferenceIrradiance]:
            references = placed_references(
                placements,
                env,
                GUI_REFERENCE_RAYS,
                lights=lamps,
                progress=progress,
                cancel=cancel,
            )
            if estimates is None:
                return references
            return [
                refine_reference(
                    placement.mesh,
                    placement.environment(env),
                    reference,
                    estimate,
                    GUI_REFERENCE_MAX_RAYS,
                    lights=placement.near_lights(lamps),
                    progress=progress,
                    cancel=cancel,
                )
                for placement, reference, estimate in zip(
                    placements, references, estimates, strict=True
                )
            ]

        def done(references: list[ReferenceIrradiance]) -> None:
            for i, key, ref in zip(todo, keys, references, strict=True):
                if i < len(self.model.meshes) and self.model.reference_key(i) == key:
                    self.model.set_reference(i, ref)
                else:
                    self.warning.emit("the orientation changed while tracing: reference dropped")

        job = self.start_task(work, f"{len(todo)} mesh(es)", "Tracing the reference of")
        job.succeeded.connect(done)
        self.tracing = job
        return job

    def _shown_irradiance(self, todo: Sequence[int]) -> list | None:
        """The view's model irradiance (N, 3) of each mesh in ``todo``, or None without a view."""
        view = getattr(self._window, "view", None)
        if view is None or any(i >= len(view.meshes) for i in todo):
            return None
        return [view.meshes[i].model_irradiance() for i in todo]

    def auto_plan(self) -> TaskJob | None:
        """Plan the cheapest model within :attr:`auto_target` for the selected mesh, apply it.

        :func:`shvis.accuracy.plan.plan` on the mesh under the current orientation; then the
        lights are taken out, the mesh re-baked with the chosen rays and scheme, and lmax set.
        """
        entry, index = self.model.selected_mesh(), self.model.selected
        if entry is None or self.model.environment is None:
            self.error.emit("Auto", "open a mesh and an environment first")
            return None
        mesh = entry.baked
        env = entry.placement.environment(self.model.oriented_environment())

        target = self.auto_target

        def work(progress: ProgressFn, cancel: CancelFn) -> Plan:
            progress(0, mesh.n_points)
            return plan(
                mesh, env, target.tol, metric=target.metric, p99=target.p99, max_lights=MAX_LIGHTS
            )

        def apply(result: Plan) -> None:
            self.planned.emit(result)
            self.model.set_max_lights(len(result.lights))
            lmax = result.candidate.lmax
            bake = self.start_bake(
                mesh, entry.name, result.bake_settings(), entry.source, replace=index
            )
            bake.succeeded.connect(lambda _: self.model.set_lmax(lmax))

        job = self.start_task(work, entry.name, "Planning")
        job.succeeded.connect(apply)
        return job
