"""The sweep engine's throughput against a plain loop, Ray against the local pool, its memory.

1. **Engine against a loop.** The same simulations (fig2, value maps of 400
   updates, sessions of at most 300 steps, 2 decays x ``--simulations / 2``
   seeds) run by a plain loop that calls the one-simulation function
   (:func:`~attentional.engine.tasks.simulate`) in this process,
   its value maps made beforehand, and by the engine with one worker (in this
   process too: records, value-map files, tables). Ratio: engine time over loop
   time (1.0 = no overhead).
2. **Ray against local.** The same sweep on the local pool with 2 workers and
   on a local Ray head with 2 CPUs, Ray's start-up timed apart. Ratio: Ray's
   time over the pool's (goal: at most 1.15).
3. **Memory.** The driver's peak resident memory for ``--tiny`` and a tenth of
   it tiny simulations (100 grid points, a 5x5 layout, exact maps, sessions of
   20 steps, 2 workers), each sweep in a process of its own. Ratio: the large
   over the small (1.0: bounded, it does not grow with the number of
   simulations). The bootstrap of one grid point's intervals holds resamples x
   simulations draws at once (at most 10^7, 80 MB: the config's bound).

Run: ``.venv/bin/python benchmarks/sweep.py [--simulations 200] [--tiny 10000] [--no-ray]``
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

SMALL = """\
[experiment]
simulations = {seeds}
moving = 3

[training]
iterations = 400
snapshots = [200]

[world]
max_steps = 300

[sweep]
"agent.decay" = [0.1, 0.9]
"""

POINTS = 100
"""Grid points of the tiny sweeps (each with a hundredth of the simulations)."""

TINY_LAYOUT = "A....\n.....\n.....\n.....\nB...C\n"

TINY = """\
[experiment]
simulations = {simulations}
moving = 0
layout = "{layout}"
bootstrap_resamples = 1000

[world]
max_steps = 20

[sweep]
"agent.decay" = {decays}
level = ["exact"]
"""


def _sweep(folder: Path, text: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "sweep.toml"
    path.write_text(text, encoding="utf-8")
    return path


REPEATS = 2
"""Each side is timed this many times, alternately; the fastest counts (a shared machine)."""


def engine_against_loop(folder: Path, simulations: int) -> float:
    from attentional.engine.backends import LocalBackend
    from attentional.engine.grid import load_sweep
    from attentional.engine.sweep import run_sweep
    from attentional.engine.tasks import simulate, value_map_set

    sweep = load_sweep(_sweep(folder, SMALL.format(seeds=simulations // 2)))
    points = {point.index: point for point in sweep.points}

    def loop() -> None:
        sets = {}
        for task in sweep.tasks():
            point = points[task.point]
            spec = value_map_set(point.config, point.level, task.seed, (400,))
            if spec.key not in sets:
                sets[spec.key] = spec.make()
            simulate(point.config, point.level, task, spec.key, sets[spec.key])

    def engine(run: int) -> None:
        out = folder / f"engine-{run}"
        run_sweep(sweep, out, lambda: LocalBackend(1), show_progress=False)

    warm = load_sweep(_sweep(folder / "warm", SMALL.format(seeds=1)))  # compiles, caches
    run_sweep(warm, folder / "warm" / "out", lambda: LocalBackend(1), show_progress=False)
    loops, engines = [], []
    for run in range(REPEATS):
        loops.append(_timed(loop))
        engines.append(_timed(lambda run=run: engine(run)))
    best_loop, best_engine = min(loops), min(engines)
    print(
        f"{sweep.size} simulations, in this process: plain loop {best_loop:.1f} s, engine"
        f" {best_engine:.1f} s (fastest of {REPEATS} each)"
    )
    print(f"  ratio engine / loop: {best_engine / best_loop:.2f} (1.00: no overhead)")
    return best_engine / best_loop


def _timed(work: Any) -> float:
    started = time.perf_counter()
    work()
    return time.perf_counter() - started


def ray_against_local(folder: Path, simulations: int) -> float:
    from attentional.engine.backends import LocalBackend
    from attentional.engine.grid import load_sweep
    from attentional.engine.ray_backend import RayBackend
    from attentional.engine.sweep import run_sweep

    sweep = load_sweep(_sweep(folder, SMALL.format(seeds=simulations // 2)))
    started = time.perf_counter()
    backend = RayBackend(2, None)
    startup = time.perf_counter() - started
    locals_, rays = [], []
    try:
        for run in range(REPEATS):
            out = folder / f"local-{run}"
            locals_.append(
                _timed(lambda out=out: run_sweep(sweep, out, lambda: LocalBackend(2), None, False))
            )
            out = folder / f"ray-{run}"
            rays.append(
                _timed(
                    lambda out=out: run_sweep(sweep, out, lambda: _KeptOpen(backend), None, False)
                )
            )
    finally:
        backend.close()
    same = (folder / "local-0" / "sweep.csv").read_bytes() == (
        folder / "ray-0" / "sweep.csv"
    ).read_bytes()
    local, ray = min(locals_), min(rays)
    print(
        f"{sweep.size} simulations, 2 workers: local pool {local:.1f} s, Ray {ray:.1f} s"
        f" (fastest of {REPEATS} each; + {startup:.1f} s to start Ray's head once); same"
        f" table: {same}"
    )
    print(f"  ratio Ray / local: {ray / local:.2f} (goal: <= 1.15)")
    return ray / local


class _KeptOpen:
    """A backend whose ``close`` does nothing (so that two runs share one Ray head)."""

    def __init__(self, backend: Any) -> None:
        self.backend = backend

    def run(self, *args: Any) -> Any:
        return self.backend.run(*args)

    def close(self) -> None:
        pass


def peak_memory(simulations: int) -> None:
    """In a process of its own: one tiny sweep; print the driver's peak RSS as JSON."""
    from attentional.engine.backends import LocalBackend
    from attentional.engine.grid import load_sweep
    from attentional.engine.sweep import run_sweep

    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        (folder / "tiny.txt").write_text(TINY_LAYOUT, encoding="utf-8")
        decays = [round(0.01 * k, 2) for k in range(POINTS)]  # 100 grid points
        text = TINY.format(
            simulations=max(1, simulations // POINTS), layout=folder / "tiny.txt", decays=decays
        )
        sweep = load_sweep(_sweep(folder, text))
        started = time.perf_counter()
        run_sweep(sweep, folder / "out", lambda: LocalBackend(2), show_progress=False)
        seconds = time.perf_counter() - started
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux
    print(json.dumps({"simulations": simulations, "peak_mib": peak, "seconds": seconds}))


def memory(tiny: int) -> float:
    found = {}
    for count in (max(1, tiny // 10), tiny):
        output = subprocess.run(
            [sys.executable, __file__, "--peak-memory", str(count)],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        found[count] = json.loads(output.strip().splitlines()[-1])
    small, large = (found[count] for count in sorted(found))
    for entry in (small, large):
        print(
            f"{entry['simulations']:>6} tiny simulations: driver peak {entry['peak_mib']:.0f} MiB"
            f" ({entry['seconds']:.1f} s)"
        )
    ratio = large["peak_mib"] / small["peak_mib"]
    print(f"  ratio of peaks: {ratio:.2f} (1.00: bounded)")
    return ratio


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--simulations", type=int, default=200, help="simulations of 1 and 2")
    parser.add_argument("--tiny", type=int, default=10_000, help="tiny simulations of 3")
    parser.add_argument("--no-ray", action="store_true", help="leave out Ray against local")
    parser.add_argument("--peak-memory", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.peak_memory is not None:
        peak_memory(args.peak_memory)
        return
    with tempfile.TemporaryDirectory() as name:
        engine_against_loop(Path(name) / "loop", args.simulations)
        if not args.no_ray:
            ray_against_local(Path(name) / "backends", args.simulations)
    memory(args.tiny)


if __name__ == "__main__":
    main()
