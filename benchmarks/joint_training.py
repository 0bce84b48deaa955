"""The joint policy's training time against the separate value maps' total, in one process.

The separate maps are every value map of the layout, ``--iterations`` Q updates
each; the joint table gets their total (SPEC 5's first budget). Both run the
same kernel (:func:`attentional.learning.qlearning.q_learning`), after a warm-up
that compiles it, and are timed in CPU seconds of this process (the machine is
shared). Prints both times, the rates, their ratio (joint / separate, at equal
updates), the time of building the tables, and what the 100x budget costs.

Run: ``.venv/bin/python benchmarks/joint_training.py [--layout fig2] [--iterations N]``
"""

from __future__ import annotations

import argparse
import time

from attentional.learning.config import TrainingConfig
from attentional.learning.joint import JOINT, JointConfig, separate_budget
from attentional.learning.joint_training import joint_problem, joint_training
from attentional.learning.qlearning import q_learning
from attentional.learning.subproblems import build_subproblem, goal_names
from attentional.learning.training import learner_rng
from attentional.world.config import WorldConfig
from attentional.world.layout import load_layout


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layout", default="fig2", help="layout name or path")
    parser.add_argument("--iterations", type=int, default=1_000_000, help="updates per map")
    args = parser.parse_args()
    layout = load_layout(args.layout)
    training = TrainingConfig(iterations=args.iterations)
    world, config = WorldConfig(), JointConfig()

    start = time.process_time()
    problems = [build_subproblem(goal, layout, training, world) for goal in goal_names(layout)]
    separate_build = time.process_time() - start
    start = time.process_time()
    joint = joint_problem(layout, world, config)
    joint_build = time.process_time() - start
    for problem in (*problems, joint):  # compile (or load) the kernel for every table shape
        q_learning(problem, training, learner_rng(0, problem.goal), checkpoints=[1000])

    start = time.process_time()
    for problem in problems:
        q_learning(problem, training, learner_rng(0, problem.goal), checkpoints=[args.iterations])
    separate = time.process_time() - start
    total = separate_budget(layout, args.iterations)
    settings = joint_training(training, config)
    start = time.process_time()
    q_learning(joint, settings, learner_rng(0, JOINT), checkpoints=[total])
    joint_time = time.process_time() - start

    print(
        f"{layout.name}: {len(problems)} value maps x {args.iterations:,} updates"
        f" = {total:,} updates; the joint table: {joint.num_states:,} states"
        f" x {joint.num_actions} actions"
    )
    print(f"separate maps: {separate:7.2f} s CPU ({total / separate / 1e6:5.1f} M updates/s)")
    print(f"joint table:   {joint_time:7.2f} s CPU ({total / joint_time / 1e6:5.1f} M updates/s)")
    print(f"ratio joint / separate at equal updates: {joint_time / separate:.1f}x")
    print(f"building the tables: separate {separate_build:.1f} s, joint {joint_build:.1f} s CPU")
    multiple = max(config.budget_multiples)
    print(
        f"the joint's {multiple}x budget ({multiple * total:,} updates):"
        f" about {multiple * joint_time / 60:.0f} min CPU per seed"
    )


if __name__ == "__main__":
    main()
