"""Exact reference maps (SPEC 2): value iteration, or the immediate reward where the MDP is local.

The "fully trained" reference of a map is the optimal Q function of the
same sub-problem the learner samples from. For ``avoid_sobj`` and
``avoid_minus``, whose clutter beyond the neighbourhood is unknown, SPEC 2
takes the expected immediate reward of each move instead.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from attentional.learning.config import TrainingConfig
from attentional.learning.mdp import SubProblem

WORK_PER_CALL = 1 << 22
"""Table entries (state, action, outcome) one kernel call sweeps at most, about 10 ms of work.

Between calls the interpreter runs, so a Ctrl-C or SIGTERM stops a long value
iteration within a call's time; where a run stops between calls does not
change its result.
"""


@njit(cache=True)
def _value_iteration_kernel(
    next_state: np.ndarray,
    reward: np.ndarray,
    is_terminal: np.ndarray,
    probability: np.ndarray,
    gamma: float,
    tolerance: float,
    max_sweeps: int,
    q: np.ndarray,
    value: np.ndarray,
    cursor: np.ndarray,
    largest_change: np.ndarray,
    work_limit: int,
) -> bool:
    """Continue value iteration in place for about ``work_limit`` table entries.

    Args:
        next_state: See :class:`SubProblem` (and the other tables).
        reward: See :class:`SubProblem`.
        is_terminal: See :class:`SubProblem`.
        probability: See :class:`SubProblem`.
        gamma: Discount factor.
        tolerance: Largest change of the last sweep.
        max_sweeps: Give up after this many sweeps.
        q: ``(S, A)`` float64, updated in place (zeros before the first call).
        value: ``(S,)`` float64 work array: ``max_a Q(s, a)`` at the current sweep's start.
        cursor: int64 ``[sweeps started, next state of the current sweep]``, updated in place.
        largest_change: float64 ``[largest change of the current sweep so far]`` (inf at
            first), updated in place.
        work_limit: Stop after the first state that brings the entries swept to this many.

    Returns:
        Whether the iteration is over: converged, or out of sweeps.
    """
    num_states, num_actions, num_outcomes = next_state.shape
    sweeps = cursor[0]
    first = cursor[1]
    delta = largest_change[0]
    work = 0
    is_over = False
    while work < work_limit:
        if first == 0:
            if sweeps >= max_sweeps:
                is_over = True
                break
            sweeps += 1
            for s in range(num_states):
                best = q[s, 0]
                for a in range(1, num_actions):
                    if q[s, a] > best:
                        best = q[s, a]
                value[s] = best
            delta = 0.0
            work += num_states * num_actions
        s = first
        while s < num_states:  # at least one state per call: every call moves on
            for a in range(num_actions):
                total = 0.0
                for k in range(num_outcomes):
                    p = probability[s, a, k]
                    if p > 0.0:
                        if is_terminal[s, a, k]:
                            total += p * reward[s, a, k]
                        else:
                            total += p * (reward[s, a, k] + gamma * value[next_state[s, a, k]])
                change = abs(total - q[s, a])
                if change > delta:
                    delta = change
                q[s, a] = total
            s += 1
            work += num_actions * num_outcomes
            if work >= work_limit:
                break
        first = s
        if first == num_states:
            first = 0
            if delta <= tolerance:
                is_over = True
                break
    cursor[0] = sweeps
    cursor[1] = first
    largest_change[0] = delta
    return is_over


def value_iteration(
    problem: SubProblem, gamma: float, tolerance: float = 1e-12, max_sweeps: int = 100_000
) -> np.ndarray:
    """The optimal Q function of a sub-problem, by value iteration from Q = 0.

    ``Q(s, a) = sum_k p_k (r_k + gamma * [not terminal_k] * max_a' Q(s'_k, a'))``,
    swept until no value changes by more than ``tolerance``. A step cap is a
    time limit, not part of the MDP, so it plays no role here. The kernel runs
    in calls of :data:`WORK_PER_CALL` entries, so a signal stops it within one.

    Args:
        problem: The sub-problem.
        gamma: Discount factor.
        tolerance: Largest change of the last sweep.
        max_sweeps: Give up after this many sweeps.

    Returns:
        ``(S, A)`` float64.

    Raises:
        RuntimeError: If it did not converge within ``max_sweeps``.
    """
    q = np.zeros((problem.num_states, problem.num_actions))
    value = np.zeros(problem.num_states)
    cursor = np.zeros(2, dtype=np.int64)
    largest_change = np.array([np.inf])
    tables = (problem.next_state, problem.reward, problem.is_terminal, problem.probability)
    while not _value_iteration_kernel(
        *tables, gamma, tolerance, max_sweeps, q, value, cursor, largest_change, WORK_PER_CALL
    ):
        pass  # the interpreter runs here: a pending Ctrl-C or SIGTERM is raised
    sweeps, delta = int(cursor[0]), float(largest_change[0])
    if delta > tolerance:
        raise RuntimeError(
            f"value iteration of {problem.goal} did not converge in {sweeps} sweeps"
            f" (last change {delta:.3g})"
        )
    return q


def immediate_reward(problem: SubProblem) -> np.ndarray:
    """The expected immediate reward of each state and action, ``sum_k p_k r_k``."""
    return np.asarray(np.sum(problem.probability * problem.reward, axis=2))


def exact_q(problem: SubProblem, config: TrainingConfig) -> np.ndarray:
    """The exact reference map of a sub-problem, by its ``exact_method`` (SPEC 2)."""
    if problem.exact_method == "immediate_reward":
        return immediate_reward(problem)
    return value_iteration(problem, config.gamma, config.vi_tolerance, config.vi_max_sweeps)
