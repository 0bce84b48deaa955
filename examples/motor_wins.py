"""How many steps each goal's leaf held the motor in a session, read from its trace.

python examples/motor_wins.py run/trace.npz
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from attentional.sessions.trace import load_trace


def motor_wins(trace_file: str | Path) -> dict[str, int]:
    """Steps in which each leaf produced the motor action (leaves that never did left out)."""
    trace = load_trace(trace_file)
    goal_ids = [str(goal_id) for goal_id in trace["goal_ids"]]
    leaf = trace["motor_leaf"]  # per step: the index of the acting leaf, -1 for none
    counts = np.bincount(leaf[leaf >= 0], minlength=len(goal_ids))
    return {goal_id: int(n) for goal_id, n in zip(goal_ids, counts, strict=True) if n}


if __name__ == "__main__":
    for goal_id, steps in motor_wins(sys.argv[1]).items():
        print(f"{goal_id:<12} {steps:5d}")
