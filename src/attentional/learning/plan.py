"""What a training run will make and the memory it needs, worked out before it starts (SPEC 2, 5).

``attentional train`` prints the plan of a large run, refuses one that would
not fit in the memory available, and with ``--dry-run`` prints the plan and
stops. The separate maps' tables are built to read their sizes (they are
small: a second on a 200 x 200 layout); the joint table's are counted from the
layout, its energy bins and actions, without building anything.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from attentional.learning.config import TrainingConfig
from attentional.learning.joint import JOINT, JointConfig
from attentional.learning.joint_files import joint_level
from attentional.learning.joint_space import (
    JOINT_BUILD_BYTES_PER_ENTRY,
    joint_num_outcomes,
    joint_reward_bound,
    num_joint_states,
)
from attentional.learning.subproblems import build_subproblem
from attentional.npz import MEMORY_SHARE, available_memory
from attentional.world.config import WorldConfig
from attentional.world.grid import NUM_GRIPPER_ACTIONS, moves
from attentional.world.layout import Layout

__all__ = ["JOINT_BUILD_BYTES_PER_ENTRY", "MEMORY_SHARE", "available_memory"]

FLOAT_BYTES = 8
"""Bytes of one float64 entry of a Q table or a value array."""
MDP_BYTES_PER_ENTRY = 8 + 8 + 1 + 8 + 8
"""Bytes per (state, action, outcome) of a :class:`~.mdp.SubProblem`: next state, reward,
terminal flag, probability and cumulative probability."""


@dataclass(frozen=True)
class TablePlan:
    """One value map or joint table a run makes, and what it holds while it is made.

    Attributes:
        name: The value map's name (``"goto_A"``, ``"joint"``).
        num_states: Rows of its Q table.
        num_actions: Columns of its Q table.
        num_outcomes: Outcomes per (state, action) of its MDP (at most).
        num_q_tables: Q tables (and snapshots) held at once.
        build_bytes: Peak bytes while its MDP is built.
        work: What making it takes: updates, or sweeps of value iteration.
    """

    name: str
    num_states: int
    num_actions: int
    num_outcomes: int
    num_q_tables: int
    build_bytes: int
    work: str

    @property
    def q_bytes(self) -> int:
        """Bytes of one Q table: states times actions times 8."""
        return self.num_states * self.num_actions * FLOAT_BYTES

    @property
    def mdp_bytes(self) -> int:
        """Bytes of its MDP's tables."""
        return self.num_states * self.num_actions * self.num_outcomes * MDP_BYTES_PER_ENTRY

    @property
    def peak_bytes(self) -> int:
        """The most it holds at once: building its MDP, or the MDP with its Q tables."""
        return max(self.build_bytes, self.mdp_bytes + self.num_q_tables * self.q_bytes)


@dataclass(frozen=True)
class TrainingPlan:
    """The tables of one ``attentional train`` run, made one after another.

    Attributes:
        tables: The value maps or the joint table, in the order made.
    """

    tables: tuple[TablePlan, ...]

    @property
    def peak_bytes(self) -> int:
        """The most the run holds at once (one table at a time; 0 with none)."""
        return max((table.peak_bytes for table in self.tables), default=0)

    def lines(self) -> list[str]:
        """The plan as text, a line per table and one for the peak."""
        rows = [
            f"  {table.name}: {table.num_states:,} states x {table.num_actions} actions"
            f" x {table.num_outcomes} outcomes; Q table {byte_size(table.q_bytes)}"
            f" (x{table.num_q_tables}), MDP {byte_size(table.mdp_bytes)},"
            f" peak {byte_size(table.peak_bytes)}; {table.work}"
            for table in self.tables
        ]
        return [*rows, f"  peak memory about {byte_size(self.peak_bytes)}"]


def sweep_bound(gamma: float, tolerance: float, reward_bound: float, max_sweeps: int) -> int:
    """Sweeps after which value iteration from Q = 0 has surely converged (at most ``max_sweeps``).

    Sweep ``n`` changes Q by at most ``gamma^(n-1) * reward_bound`` (a
    contraction), so ``1 + log(tolerance / reward_bound) / log(gamma)`` sweeps suffice.
    """
    if reward_bound <= tolerance:
        return min(max_sweeps, 1)
    if gamma <= 0.0:
        return min(max_sweeps, 2)
    needed = 1 + math.ceil(math.log(tolerance / reward_bound) / math.log(gamma))
    return min(max_sweeps, needed)


def _learned_work(training: TrainingConfig, count: int) -> str:
    return f"{count:,} Q-learning {training.iteration_unit}s"


def separate_plan(
    layout: Layout, goals: list[str], training: TrainingConfig, world: WorldConfig, exact: bool
) -> TrainingPlan:
    """The plan of ``attentional train`` for separate value maps (builds each goal's MDP)."""
    tables = []
    for goal in goals:
        problem = build_subproblem(goal, layout, training, world)
        if not exact:
            work = _learned_work(training, training.iterations)
            num_q = len(training.checkpoints()) + 1
        elif problem.exact_method == "immediate_reward":
            work, num_q = "its expected immediate rewards", 1
        else:
            bound = float(abs(problem.reward).max(initial=0.0))
            sweeps = sweep_bound(
                training.gamma, training.vi_tolerance, bound, training.vi_max_sweeps
            )
            work, num_q = f"at most {sweeps:,} sweeps of value iteration", 2
        table = TablePlan(
            goal,
            problem.num_states,
            problem.num_actions,
            problem.num_outcomes,
            num_q,
            2 * problem.next_state.size * MDP_BYTES_PER_ENTRY,
            work,
        )
        tables.append(table)
        del problem
    return TrainingPlan(tuple(tables))


def joint_plan(
    layout: Layout,
    training: TrainingConfig,
    world: WorldConfig,
    exact: bool,
    config: JointConfig | None = None,
) -> TrainingPlan:
    """The plan of ``attentional train --joint``, counted without building anything."""
    config = config if config is not None else JointConfig()
    num_states = num_joint_states(layout, config, world)
    num_actions = len(moves(world.connectivity)) * NUM_GRIPPER_ACTIONS
    num_outcomes = joint_num_outcomes(layout, world, config)
    if exact:
        bound = joint_reward_bound(config, world)
        sweeps = sweep_bound(config.gamma, training.vi_tolerance, bound, training.vi_max_sweeps)
        work, num_q = f"at most {sweeps:,} sweeps of value iteration", 2
    else:
        counts = [int(joint_level(layout, count, world)) for count in training.checkpoints()]
        work, num_q = _learned_work(training, max(counts)), len(counts) + 1
    build = num_states * num_actions * num_outcomes * JOINT_BUILD_BYTES_PER_ENTRY
    table = TablePlan(JOINT, num_states, num_actions, num_outcomes, num_q, build, work)
    return TrainingPlan((table,))


_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}


def byte_size(count: int) -> str:
    """A byte count for people: ``"1.6 GB"`` (powers of 1024)."""
    for unit in ("T", "G", "M", "K"):
        if count >= _UNITS[unit]:
            return f"{count / _UNITS[unit]:.1f} {unit}B"
    return f"{count} B"


def parse_byte_size(text: str) -> int:
    """``"8G"``, ``"512M"``, ``"1.5GB"`` or ``"1000000"`` as bytes (powers of 1024).

    Raises:
        ValueError: Naming the text when it is not a positive size.
    """
    body = text.strip().upper().removesuffix("B").removesuffix("I")
    unit = body[-1:] if body[-1:] in _UNITS and body[-1:] else ""
    number = body[: len(body) - len(unit)].strip()
    try:
        value = float(number)
    except ValueError:
        raise ValueError(f"{text!r} is not a size such as 8G, 512M or 1000000") from None
    size = value * _UNITS[unit]
    if not math.isfinite(size) or size < 1:
        raise ValueError(f"{text!r} is not a positive size")
    return int(size)
