"""Value-iteration speed: every exact value map of a layout, and its joint table (SPEC 2, 5).

Solves each value-iteration map of the layout (and, with ``--joint``, the
joint policy's table) with :func:`attentional.learning.value_iteration.value_iteration`,
the fastest of ``--repeat`` runs each, and prints a digest of every Q table
so that two versions of the kernel can be checked to give the same bytes.

Run: ``.venv/bin/python benchmarks/value_iteration.py [--layout fig2] [--joint] [--repeat 3]``
"""

from __future__ import annotations

import argparse
import hashlib
import time

from attentional.learning.config import TrainingConfig
from attentional.learning.joint import JointConfig
from attentional.learning.joint_training import joint_problem
from attentional.learning.mdp import SubProblem
from attentional.learning.subproblems import build_subproblem, goal_names
from attentional.learning.value_iteration import value_iteration
from attentional.world.layout import load_layout


def fastest_solve(
    problem: SubProblem, gamma: float, config: TrainingConfig, repeat: int
) -> tuple[float, str]:
    """The fastest of ``repeat`` solves, in seconds, and the Q table's SHA-256 (16 hex digits)."""
    value_iteration(problem, gamma, config.vi_tolerance, config.vi_max_sweeps)  # compile or load
    seconds = float("inf")
    digest = ""
    for _ in range(repeat):
        start = time.perf_counter()
        q = value_iteration(problem, gamma, config.vi_tolerance, config.vi_max_sweeps)
        seconds = min(seconds, time.perf_counter() - start)
        digest = hashlib.sha256(q.tobytes()).hexdigest()[:16]
    return seconds, digest


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layout", default="fig2")
    parser.add_argument("--joint", action="store_true", help="also the joint table (slow)")
    parser.add_argument("--repeat", type=int, default=3, help="runs of each; the fastest counts")
    args = parser.parse_args()
    layout = load_layout(args.layout)
    config = TrainingConfig()
    total = 0.0
    for goal in goal_names(layout):
        problem = build_subproblem(goal, layout, config)
        if problem.exact_method != "value_iteration":
            continue
        seconds, digest = fastest_solve(problem, config.gamma, config, args.repeat)
        total += seconds
        print(f"  {goal:<20} {problem.num_states:>8} states  {seconds * 1e3:9.2f} ms  {digest}")
    print(f"separate maps of {args.layout}, fastest of {args.repeat}: {total * 1e3:.2f} ms")
    if args.joint:
        joint = JointConfig()
        problem = joint_problem(layout, config=joint)
        seconds, digest = fastest_solve(problem, joint.gamma, config, args.repeat)
        print(f"joint table, {problem.num_states} states: {seconds:.3f} s  {digest}")


if __name__ == "__main__":
    main()
