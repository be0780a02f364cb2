"""One large Dask bake in a process of its own, reporting its memory: ``python -m``.

``python -m shvis.bench.memory_probe --vertices N --rays R --workers W --out DIR
[--in-memory]`` builds
:func:`shvis.mesh.generate.large_torus` of N vertices, bakes it (lmax 4, shadowed) on a
LocalCluster of W one-thread workers with the results memory-mapped in a scratch
directory (:mod:`shvis.bake.bake_arrays`), saves the ``.vtp`` atomically into DIR and
prints one JSON line: seconds per phase, the output's size, and memory in bytes --

* ``client_peak_rss``: the kernel's high-water mark of this process (``VmHWM``), which
  counts the memory-mapped result pages while they are resident;
* ``client_peak_anon``: the highest anonymous memory (``RssAnon``, sampled every 20 ms) --
  what the process holds itself, the mesh included, the page cache not -- and
  ``phase_peak_anon``, the same per phase (``mesh``: building it; ``bake``; ``save``);
* ``worker_peak_rss``: each worker's ``VmHWM`` (its own: the counter restarts at exec,
  unlike ``ru_maxrss``, which a spawned process inherits from its parent).

A process per run, so one run's peak is not the next one's floor.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import threading
import time
from pathlib import Path


def status_bytes(field: str) -> int:
    """A ``kB`` field of ``/proc/self/status`` (``VmHWM``, ``RssAnon``...) in bytes."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) * 1024
    raise KeyError(field)


class AnonSampler(threading.Thread):
    """Samples this process' ``RssAnon`` every ``interval`` seconds; ``peak`` the highest."""

    def __init__(self, interval: float = 0.02) -> None:
        super().__init__(daemon=True)
        self.interval, self.peak, self.done = interval, status_bytes("RssAnon"), threading.Event()

    def run(self) -> None:
        """Sample until stopped."""
        while not self.done.wait(self.interval):
            self.peak = max(self.peak, status_bytes("RssAnon"))

    def stop(self) -> int:
        """Stop sampling; the peak seen."""
        self.done.set()
        self.join()
        return max(self.peak, status_bytes("RssAnon"))


def probe(vertices: int, rays: int, workers: int, out_dir: Path, mapped: bool = True) -> dict:
    """Build, bake on Dask, save; times and memory (module doc).

    ``mapped`` False keeps the results in memory (the baseline: the same work).
    """
    from shvis.bake import bake, save_baked
    from shvis.bake.baked import BakedMesh
    from shvis.bake.distributed import local_client
    from shvis.mesh.generate import large_torus

    phases: dict[str, int] = {}

    def phase(name: str, sampler: AnonSampler | None) -> AnonSampler:
        """End the running phase (its peak recorded) and start sampling the next."""
        if sampler is not None:
            phases[name] = sampler.stop()
        fresh = AnonSampler()
        fresh.start()
        return fresh

    with local_client(workers) as client:
        sampler = phase("", None)
        t0 = time.perf_counter()
        mesh = large_torus(vertices)
        t1 = time.perf_counter()
        sampler = phase("mesh", sampler)
        anon_mesh = status_bytes("RssAnon")
        with tempfile.TemporaryDirectory(dir=out_dir, prefix=".bake-") as scratch:
            baked = bake(
                mesh,
                lmax=4,
                mode="shadowed",
                rays=rays,
                client=client,
                scratch=scratch if mapped else None,
            )
            t2 = time.perf_counter()
            sampler = phase("bake", sampler)
            path = save_baked(baked, Path(out_dir) / f"torus-{vertices}.vtp")
            t3 = time.perf_counter()
            sampler = phase("save", sampler)
            result_bytes = BakedMesh.from_polydata(baked).array_bytes()
            del baked
        worker_peaks = client.run(status_bytes, "VmHWM")
    sampler.stop()
    return {
        "vertices": mesh.n_points,
        "triangles": mesh.n_cells,
        "rays": rays,
        "workers": workers,
        "memory_mapped": mapped,
        "seconds": {"mesh": t1 - t0, "bake": t2 - t1, "save": t3 - t2},
        "mesh_bytes": int(mesh.points.nbytes * 2 + mesh.n_cells * 3 * 8),
        "result_bytes": int(result_bytes),
        "file_bytes": path.stat().st_size,
        "client_anon_after_mesh": anon_mesh,
        "client_peak_anon": max(phases.values()),
        "phase_peak_anon": phases,
        "client_peak_rss": status_bytes("VmHWM"),
        "worker_peak_rss": sorted(worker_peaks.values()),
    }


def main() -> None:
    """Command line: see the module docstring."""
    parser = argparse.ArgumentParser(prog="python -m shvis.bench.memory_probe")
    parser.add_argument("--vertices", type=int, required=True)
    parser.add_argument("--rays", type=int, default=16)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--in-memory", action="store_true", help="results in RAM (baseline)")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    print(json.dumps(probe(args.vertices, args.rays, args.workers, args.out, not args.in_memory)))


if __name__ == "__main__":
    main()
