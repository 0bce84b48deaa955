"""Deliveries of the joint policy (SPEC 5) on a layout: its exact table and its learned ones.

For each seed, the joint tables of :func:`attentional.learning.joint_training.joint_value_maps`
(read from ``--dir/seed-S/joint-*.npz``, trained and written there when missing: about
1,100M updates per seed on fig2, tens of minutes each) act through the ``joint``
rule in the seed's world (generated moving objects), in sessions of ``--steps``
steps that only the step limit ends (10,000 transports, never reached), and in one default
session (10 deliveries or 5000 steps). Prints, per level, the deliveries of each
seed and their mean.

Run: ``.venv/bin/python benchmarks/joint_deliveries.py [--layout fig2] [--seeds 5]
[--dir runs/joint] [--steps 3000] [--train-only]``
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import gymnasium as gym

from attentional import ENV_ID
from attentional.attentional_agent import AttentionalAgent
from attentional.learning.config import TrainingConfig
from attentional.learning.joint import JOINT
from attentional.learning.joint_training import joint_value_maps
from attentional.sessions.session import run_session
from attentional.sessions.simulation import exact_value_maps
from attentional.world.config import WorldConfig
from attentional.world.layout import load_layout


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layout", default="fig2", help="layout name or path")
    parser.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1")
    parser.add_argument("--dir", type=Path, default=Path("runs/joint"), help="tables per seed")
    parser.add_argument("--steps", type=int, default=3000, help="steps of a counted session")
    parser.add_argument("--train-only", action="store_true", help="write the tables, no sessions")
    args = parser.parse_args()
    layout = load_layout(args.layout)
    training, world = TrainingConfig(), WorldConfig()
    tables = {}
    for seed in range(args.seeds):
        start = time.perf_counter()
        tables[seed] = joint_value_maps(
            layout, training, world, seed, directory=args.dir / f"seed-{seed}"
        )
        print(f"seed {seed}: tables ready in {time.perf_counter() - start:.0f} s", flush=True)
    if args.train_only:
        return
    separate = exact_value_maps(layout, training, world)
    long_world = WorldConfig(max_steps=args.steps, transport_commands=10_000)
    results: dict[str, dict[str, list[float]]] = {}
    for seed, by_level in tables.items():
        for level, q in by_level.items():
            row = results.setdefault(str(level), {"long": [], "session": [], "steps": []})
            for config, key in ((long_world, "long"), (world, "session")):
                env = gym.make(ENV_ID, layout=layout, config=config)
                value_maps = {**separate, JOINT: q}
                agent = AttentionalAgent(layout, value_maps, world=config, seed=seed, rule="joint")
                summary = run_session(env, agent, seed=seed, record_trace=False).summary
                row[key].append(summary["deliveries"])
                if key == "session":
                    row["steps"].append(summary["steps"])
    print(f"{args.layout}, seeds 0..{args.seeds - 1}, generated moving objects")
    print(f"{'level':>12} | deliveries per {args.steps} steps (mean; per seed) |"
          " default session: deliveries, steps (means)")  # fmt: skip
    for level, row in results.items():
        per_seed = ", ".join(str(int(d)) for d in row["long"])
        print(
            f"{level:>12} | {statistics.mean(row['long']):6.1f} ({per_seed}) |"
            f" {statistics.mean(row['session']):5.1f}, {statistics.mean(row['steps']):6.0f}"
        )


if __name__ == "__main__":
    main()
