"""Tabular Q-learning over a :class:`SubProblem` (SPEC 2): a numba kernel and its plain-Python twin.

The algorithm, one update per step:

1. At an episode's start, an exploring start: a state drawn uniformly from
   the sub-problem's start states.
2. Epsilon-greedy: with probability epsilon a uniformly random action, else
   a greedy one by the tie rule of :mod:`.policy` (actions within
   ``tie_tolerance`` of the best, one of them uniformly at random).
3. An outcome drawn from the tables; the update of :func:`q_update`, which
   bootstraps unless the outcome is terminal. An episode cut by its step cap
   is a time limit, so its last update bootstraps as usual.

Randomness comes from one numpy ``Generator`` only, drawn in blocks of
uniforms outside the kernel. The kernel and its plain-Python twin are one
body (the twin is :func:`run_kernel` run by the interpreter), consuming the
block in this order (one uniform for each exploring start, one for the epsilon test, one
for the random or tie-breaking choice when there is more than one candidate,
one for the outcome when there is more than one), so for the same seed they
produce the same Q table bit for bit. The stream does not depend on where a
run stops for a snapshot: a map saved at 500K is the same whether or not
the run also stopped at 250K.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numba import njit

from attentional.learning.config import TrainingConfig
from attentional.learning.mdp import SubProblem
from attentional.learning.policy import collect_ties, compiled
from attentional.learning.twins import plain_twin

BLOCK_SIZE = 1 << 16
"""Uniforms drawn from the generator at a time (part of the stream's definition)."""
UNIFORMS_PER_UPDATE = 4
"""The most uniforms one update consumes; a kernel stops when fewer are left in its block."""
NO_STATE = -1
"""Cursor state meaning "the next update starts an episode"."""

ProgressCallback = Callable[[int], None]
"""Called with the iterations done so far."""

_collect_ties = compiled(collect_ties)


@njit(cache=True)
def q_update(q_tm1: float, r_t: float, discount_t: float, max_q_t: float, alpha: float) -> float:
    """One Q-learning update [paper: Q-learning, alpha, gamma; SPEC 2].

    ``Q(s, a) <- Q(s, a) + alpha * (r + discount * max_a' Q(s', a') - Q(s, a))``,
    with ``discount_t`` = gamma, or 0 when the outcome is terminal.

    Args:
        q_tm1: ``Q(s_{t-1}, a_{t-1})`` before the update.
        r_t: The reward of the transition.
        discount_t: gamma, or 0 at a terminal outcome.
        max_q_t: ``max_a Q(s_t, a)`` of the next state.
        alpha: The step size.

    Returns:
        The updated ``Q(s_{t-1}, a_{t-1})``.
    """
    return q_tm1 + alpha * (r_t + discount_t * max_q_t - q_tm1)


@njit(cache=True)
def run_kernel(
    q: np.ndarray,
    next_state: np.ndarray,
    reward: np.ndarray,
    is_terminal: np.ndarray,
    cumulative: np.ndarray,
    start_states: np.ndarray,
    episode_cap: int,
    alpha: float,
    gamma: float,
    epsilon: float,
    tie_tolerance: float,
    uniforms: np.ndarray,
    position: int,
    cursor: np.ndarray,
    stop_updates: int,
    stop_episodes: int,
) -> int:
    """Run Q-learning updates in place until a stop count is reached or the block runs low.

    A greedy choice is the tie rule of :mod:`.policy`. The same lines also run
    interpreted: :func:`run_reference`.

    Args:
        q: ``(S, A)`` float64 Q table, updated in place.
        next_state: See :class:`SubProblem` (and the other tables).
        reward: See :class:`SubProblem`.
        is_terminal: See :class:`SubProblem`.
        cumulative: See :class:`SubProblem`.
        start_states: See :class:`SubProblem`.
        episode_cap: Steps after which an episode is cut (bootstrapping).
        alpha: Step size.
        gamma: Discount.
        epsilon: Exploration probability.
        tie_tolerance: Actions within this of the best are greedy ties.
        uniforms: The current block of uniforms in [0, 1).
        position: Index of the next unused uniform.
        cursor: int64 ``[state, episode_step, updates, episodes]``, updated in place.
        stop_updates: Stop when this many updates are done in total.
        stop_episodes: Stop when this many episodes are done in total.

    Returns:
        The new position in ``uniforms``.
    """
    num_actions = q.shape[1]
    num_outcomes = cumulative.shape[2]
    num_starts = len(start_states)
    limit = len(uniforms) - UNIFORMS_PER_UPDATE
    ties = np.zeros(num_actions, dtype=np.int64)
    state = cursor[0]
    step = cursor[1]
    updates = cursor[2]
    episodes = cursor[3]
    while position <= limit and updates < stop_updates and episodes < stop_episodes:
        if state < 0:
            state = start_states[int(uniforms[position] * num_starts)]
            position += 1
            step = 0
        if uniforms[position] < epsilon:
            action = int(uniforms[position + 1] * num_actions)
            position += 2
        else:
            position += 1
            count = _collect_ties(q[state], tie_tolerance, ties)
            if count == 1:
                action = ties[0]
            else:
                action = ties[int(uniforms[position] * count)]
                position += 1
        k = 0
        if num_outcomes > 1:
            u = uniforms[position]
            position += 1
            # Indexed in place: a row view would cost a reference count per update.
            while u >= cumulative[state, action, k]:
                k += 1
        following = next_state[state, action, k]
        terminal = is_terminal[state, action, k]
        if terminal:
            discount = 0.0
            max_q = 0.0
        else:
            discount = gamma
            max_q = q[following, 0]
            for b in range(1, num_actions):
                if q[following, b] > max_q:
                    max_q = q[following, b]
        q[state, action] = q_update(
            q[state, action], reward[state, action, k], discount, max_q, alpha
        )
        updates += 1
        step += 1
        if terminal or step >= episode_cap:
            episodes += 1
            state = NO_STATE
        else:
            state = following
    cursor[0] = state
    cursor[1] = step
    cursor[2] = updates
    cursor[3] = episodes
    return position


run_reference: Callable[..., int] = plain_twin(run_kernel)
"""The plain-Python twin of :func:`run_kernel`: the same lines, run by the interpreter.

Same arguments, same result: both give bit-identical Q tables (pinned by
the tests), which checks that numba compiles the body as Python reads it.
It is the benchmark's baseline.
"""


def q_learning(
    problem: SubProblem,
    config: TrainingConfig,
    rng: np.random.Generator,
    checkpoints: Sequence[int] | None = None,
    reference: bool = False,
    on_progress: ProgressCallback | None = None,
) -> dict[int, np.ndarray]:
    """Learn a Q table, keeping a copy at each checkpoint (SPEC 2).

    Args:
        problem: The sub-problem.
        config: alpha, gamma, epsilon, tie tolerance and the iteration unit.
        rng: The learner's own generator (consumed).
        checkpoints: Iteration counts to keep; :meth:`TrainingConfig.checkpoints` by default.
        reference: Run the kernel's lines in the interpreter instead of numba (same result,
            slowly).
        on_progress: Called with the iterations done, at checkpoints and between blocks.

    Returns:
        ``{iterations: Q}`` for each checkpoint, each ``(S, A)`` float64.
    """
    counts = sorted(set(checkpoints if checkpoints is not None else config.checkpoints()))
    if not counts or counts[0] <= 0:
        raise ValueError("checkpoints must be positive iteration counts")
    by_episode = config.iteration_unit == "episode"
    never = np.iinfo(np.int64).max
    q = np.zeros((problem.num_states, problem.num_actions))
    tables = (
        problem.next_state,
        problem.reward,
        problem.is_terminal,
        problem.cumulative,
        problem.start_states,
    )
    kernel = run_reference if reference else run_kernel
    cursor = np.array([NO_STATE, 0, 0, 0], dtype=np.int64)
    settings = (
        problem.episode_cap,
        config.alpha,
        config.gamma,
        config.epsilon,
        config.tie_tolerance,
    )
    buffer = np.empty(UNIFORMS_PER_UPDATE + BLOCK_SIZE)
    uniforms = _next_block(buffer, buffer[:0], 0, rng)
    position = 0
    snapshots: dict[int, np.ndarray] = {}
    for count in counts:
        stop_updates, stop_episodes = (never, count) if by_episode else (count, never)
        while (cursor[3] if by_episode else cursor[2]) < count:
            position = kernel(
                q, *tables, *settings, uniforms, position, cursor, stop_updates, stop_episodes
            )
            if len(uniforms) - position < UNIFORMS_PER_UPDATE:
                uniforms = _next_block(buffer, uniforms, position, rng)
                position = 0
            if on_progress is not None:
                on_progress(int(cursor[3] if by_episode else cursor[2]))
        snapshots[count] = q.copy()
    return snapshots


def _next_block(
    buffer: np.ndarray, uniforms: np.ndarray, position: int, rng: np.random.Generator
) -> np.ndarray:
    """The unused end of ``uniforms`` followed by a new block of the generator's, in ``buffer``.

    The block is drawn into ``buffer`` in place, so that no array is allocated per block
    (the stream is the one that ``rng.random(BLOCK_SIZE)`` block after block would give).
    """
    left = len(uniforms) - position
    buffer[:left] = uniforms[position:]
    rng.random(out=buffer[left : left + BLOCK_SIZE])
    return buffer[: left + BLOCK_SIZE]
