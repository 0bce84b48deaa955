"""Wall time of the Fig. 3 experiment with 1 and with 2 workers, and where the time goes.

Runs ``run_fig3`` (what ``attentional experiment fig3`` and ``make demo`` run)
twice in this process, on two fresh temporary folders: with 1 worker, then
with 2. Prints both wall times and their ratio (goal: at least 1.7x), and
checks that the two folders hold the same ``simulations.csv`` and
``summary.json`` bytes. A warm-up first compiles the numba kernels and
computes the exact maps once, so that neither timed run pays them alone
(its time is printed too).

Then the shares of training (``level_maps``: every learned map of a
simulation, snapshots included), simulation (``run_level`` at every level)
and plotting (the PNGs of a results folder), each timed directly on a few
simulations in this process and scaled to the whole run, as shares of the
1-worker run. Shares use CPU time (``time.process_time``), so that other load
on the machine does not skew them; the rest is "other" (records, CSV,
summary). The wall-time ratio, by its nature, needs a quiet machine.

Run: ``.venv/bin/python benchmarks/experiment.py [--simulations N] [--iterations N]
[--profiled K]`` (defaults: 50 simulations, 1,000,000 iterations, 3 profiled).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from attentional.experiments.config import ExperimentConfig, load_config
from attentional.experiments.fig3 import run_fig3, trace_level
from attentional.experiments.simulation import _layout, exact_maps, level_maps, run_level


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

    The CPU time is this process's only (all of it with 1 worker).
    """
    with tempfile.TemporaryDirectory(prefix=f"fig3-{workers}w-") as folder:
        out = Path(folder)
        start, cpu_start = time.perf_counter(), time.process_time()
        run_fig3(config, out, workers, show_progress=False)
        elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu_start
        csv, summary = (out / "simulations.csv").read_bytes(), (out / "summary.json").read_bytes()
        return elapsed, cpu, csv, summary


def warm_up(config: ExperimentConfig) -> float:
    """Compile the kernels and compute the exact maps (cached per process); the time taken."""
    start = time.perf_counter()
    small = config_for(1, 1_000)
    exact_maps(_layout(config.experiment.map), config.training, config.world)
    for maps in level_maps(small, 0).values():
        run_level(small, 0, maps)
    return time.perf_counter() - start


def piece_times(config: ExperimentConfig, profiled: int) -> tuple[float, float, float]:
    """CPU seconds per simulation of training and of simulation, and of plotting."""
    from attentional.viz import plots

    training = simulation = 0.0
    count = min(profiled, config.experiment.simulations)
    trace = summary = maps = None
    for index in range(count):
        seed = config.experiment.seed + index
        start = time.process_time()
        maps = level_maps(config, seed)
        middle = time.process_time()
        for level, level_map in maps.items():
            _, kept = run_level(config, seed, level_map, record_trace=level == trace_level(config))
            trace = kept if kept is not None else trace
        end = time.process_time()
        training += middle - start
        simulation += end - middle
    assert trace is not None and maps is not None
    # A summary of the right shape for the plots (its numbers do not change their cost).
    levels = [str(level) for level in config.levels()]
    row = {"mean_ratio": 0.8, "ci_low": 0.7, "ci_high": 0.9, "mean_ratio_shortest": 0.7}
    summary = {
        "simulations": config.experiment.simulations,
        "map": config.experiment.map,
        "fig3": [
            {"iterations": level, **row, "simulations_with_recharge": 1}
            for level in config.levels()
        ],
        "collisions_per_1000_steps": dict.fromkeys(levels, 1.0),
        "collision_probability": dict.fromkeys(levels, 0.5),
    }
    layout = _layout(config.experiment.map)
    with tempfile.TemporaryDirectory(prefix="plots-") as folder:
        out = Path(folder)
        start = time.process_time()
        plots.fig3(summary, out / "fig3.png")
        plots.collisions(summary, out / "collisions.png")
        plots.trajectory(layout, trace, out / "trajectory.png")
        plots.attention(trace, out / "attention.png")
        plots.value_maps(layout, maps, out / "value_maps.png")
        plotting = time.process_time() - start
    return training / count, simulation / count, plotting


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--simulations", type=int, default=50, help="simulations [50]")
    parser.add_argument(
        "--iterations", type=int, default=1_000_000, help="final training iterations [1000000]"
    )
    parser.add_argument(
        "--profiled", type=int, default=3, help="simulations timed piece by piece [3]"
    )
    args = parser.parse_args()
    config = config_for(args.simulations, args.iterations)
    print(
        f"fig3: {args.simulations} simulations, {args.iterations:,} iterations, "
        f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} at start"
    )
    print(f"warm-up (numba compilation, exact maps): {warm_up(config):7.1f} s")

    one, cpu, csv_one, summary_one = timed_run(config, 1)
    print(f"1 worker:  {one:7.1f} s wall ({cpu:.1f} s CPU)")
    two, _, csv_two, summary_two = timed_run(config, 2)
    print(f"2 workers: {two:7.1f} s wall")
    same = csv_one == csv_two and summary_one == summary_two
    print(f"speed-up: {one / two:.2f}x (goal: >= 1.7x); same bytes: {same}")

    training, simulation, plotting = piece_times(config, args.profiled)
    n = args.simulations
    # run_fig3 trains and runs the traced simulation's last learned level once more.
    total_training = (n + 1) * training
    total_simulation = n * simulation + simulation / len(config.levels())
    other = cpu - total_training - total_simulation - plotting
    print(
        f"CPU per simulation ({min(args.profiled, n)} timed): training {training:.2f} s, "
        f"sessions at {len(config.levels())} levels {simulation:.2f} s; plotting {plotting:.2f} s"
    )
    for name, seconds in (
        ("training", total_training),
        ("simulation", total_simulation),
        ("plotting", plotting),
        ("other", other),
    ):
        print(f"  {name:<10} {seconds:7.1f} s  {100 * seconds / cpu:5.1f}% of the 1-worker CPU")
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
