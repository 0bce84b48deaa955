"""Wall time of the Fig. 3 experiment with 1 and with 2 workers, and where the time goes.

Runs ``run_fig3`` (what ``attentional experiment fig3`` and ``make demo`` run)
twice in this process, on two fresh temporary folders: with 1 worker, then
with 2. Prints both wall times and their ratio (goal: at least 1.7x), and
checks that the two folders hold the same ``simulations.csv`` and
``summary.json`` bytes. A warm-up first compiles the numba kernels, so that
neither timed run pays them alone (its time is printed too); each run makes
its exact value maps once, as a real run does.

During the 1-worker run (all of it in this process) the pieces are timed
directly: training (``trained_value_maps``: every learned value map of a
seed, snapshots included, once per seed; the traced simulation's pictures read
its maps back), the exact maps (solved once), simulation (``run_level``: the
sessions at every level, and the traced one) and plotting (the PNGs). They
are printed as shares of that run's CPU time (``time.process_time``, which
other load on the machine does not inflate); the rest is "other" (records,
CSV, summary, the trace file). The wall-time
ratio, by its nature, needs a quiet machine: the load average is printed.

Run: ``.venv/bin/python benchmarks/experiment.py [--simulations N] [--iterations N]``
(defaults: 50 simulations, 1,000,000 iterations, as ``make demo``).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import resource
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from attentional.engine.run import EngineRun
from attentional.experiments.fig3 import run_fig3
from attentional.sessions.config import ExperimentConfig, load_config
from attentional.sessions.simulation import level_value_maps, run_level


def config_for(simulations: int, iterations: int) -> ExperimentConfig:
    """The configuration of ``fig3 --simulations N --iterations N`` (snapshots at quarters)."""
    quarters = sorted({iterations * k // 4 for k in (1, 2, 3)} - {0})
    return load_config(
        None,
        [
            f"experiment.simulations={simulations}",
            f"training.iterations={iterations}",
            f"training.snapshots={quarters}",
        ],
    )


def timed_run(config: ExperimentConfig, workers: int) -> tuple[float, float, bytes, bytes]:
    """Wall and CPU time of ``run_fig3`` on a fresh folder, and its CSV and summary bytes.

    The CPU time is this process's and its finished worker processes'.
    """
    with tempfile.TemporaryDirectory(prefix=f"fig3-{workers}w-") as folder:
        out = Path(folder)
        start, cpu_start = time.perf_counter(), _cpu_seconds()
        run_fig3(config, out, EngineRun(workers, show_progress=False))
        elapsed, cpu = time.perf_counter() - start, _cpu_seconds() - cpu_start
        csv, summary = (out / "simulations.csv").read_bytes(), (out / "summary.json").read_bytes()
        return elapsed, cpu, csv, summary


def _cpu_seconds() -> float:
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.process_time() + children.ru_utime + children.ru_stime


def warm_up(config: ExperimentConfig) -> float:
    """Compile the kernels (numba caches them on disk); the time taken."""
    start = time.perf_counter()
    small = config_for(1, 1_000)
    for value_maps in level_value_maps(small, 0).values():
        run_level(small, 0, value_maps)
    return time.perf_counter() - start


PLOTS = ("fig3", "collisions")
SESSION_PLOTS = ("trajectory", "attention", "value_maps")


@contextlib.contextmanager
def timing_pieces() -> Iterator[dict[str, float]]:
    """Accumulate the CPU seconds of training, simulation and plotting while in effect.

    Wraps the module attributes through which ``run_fig3`` reaches them:
    ``level_value_maps`` (training), ``run_level`` (simulation) and the plot functions.
    Only calls in this process are counted (use it with 1 worker).
    """
    from attentional.engine import tasks
    from attentional.experiments import fig3
    from attentional.sessions import simulation
    from attentional.viz import plots, session_plots

    seconds = {"training": 0.0, "exact maps": 0.0, "simulation": 0.0, "plotting": 0.0}

    def timed(piece: str, function: Callable[..., Any]) -> Callable[..., Any]:
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            start = time.process_time()
            try:
                return function(*args, **kwargs)
            finally:
                seconds[piece] += time.process_time() - start

        return wrapper

    targets: list[tuple[Any, str, str]] = [
        (simulation, "level_value_maps", "training"),
        (fig3, "level_value_maps", "training"),
        (tasks, "trained_value_maps", "training"),
        (tasks, "exact_value_maps", "exact maps"),
        (tasks, "run_level", "simulation"),
        (simulation, "run_level", "simulation"),
        (fig3, "run_level", "simulation"),
        *((plots, name, "plotting") for name in PLOTS),
        *((session_plots, name, "plotting") for name in SESSION_PLOTS),
    ]
    originals = [(module, name, getattr(module, name)) for module, name, _ in targets]
    for module, name, piece in targets:
        setattr(module, name, timed(piece, getattr(module, name)))
    try:
        yield seconds
    finally:
        for module, name, function in originals:
            setattr(module, name, function)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--simulations", type=int, default=50, help="simulations [50]")
    parser.add_argument(
        "--iterations", type=int, default=1_000_000, help="final training iterations [1000000]"
    )
    args = parser.parse_args()
    config = config_for(args.simulations, args.iterations)
    print(
        f"fig3: {args.simulations} simulations, {args.iterations:,} iterations, "
        f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start"
    )
    print(f"warm-up (numba compilation): {warm_up(config):7.1f} s")

    with timing_pieces() as pieces:
        one, cpu, csv_one, summary_one = timed_run(config, 1)
    print(f"1 worker:  {one:7.1f} s wall ({cpu:.1f} s CPU)")
    two, cpu_two, csv_two, summary_two = timed_run(config, 2)
    print(
        f"2 workers: {two:7.1f} s wall ({cpu_two:.1f} s CPU, {cpu_two / two:.2f} cores on"
        " average: the serial end and other load on the machine keep it below 2)"
    )
    same = csv_one == csv_two and summary_one == summary_two
    print(f"speed-up: {one / two:.2f}x (goal: >= 1.7x); same bytes: {same}")

    other = cpu - sum(pieces.values())
    for name, seconds in (*pieces.items(), ("other", other)):
        print(f"  {name:<10} {seconds:7.1f} s CPU  {100 * seconds / cpu:5.1f}% of the 1-worker run")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
