"""What the forward models learn each step: the modes of ``agent.fm_learning`` (SPEC 3.5).

Each step the Observer hands over the transitions that the step completed, those of
the objects in range (closer than R, where attention is) apart from those of the
other objects in sensor range, each with its novelty ``n_o``. A mode picks the ones
the models learn. ``attention`` is the paper's rule; every other mode is a control,
one function below whose docstring says what it tests and what it holds equal to
attention. Attention's *budget* in a session is its count: the transitions of
objects in range the robot saw. The counts of a session (:class:`LearningCounts`)
are kept in its record, so that equal budgets can be checked, not assumed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from attentional.agent.config import FmLearning
from attentional.agent.forward_models import Displacement
from attentional.world.grid import Cell


class Transition(NamedTuple):
    """One transition an object completed this step, as the Observer saw it.

    Attributes:
        object_id: The object's id.
        cell: Its cell the step before, where the transition starts.
        last: Its displacement into ``cell`` (the key's second half).
        following: Its displacement out of ``cell``, just seen.
        novelty: ``n_o`` of SPEC 3.3, the S-AI's input: ``min(1, error / 2)`` of the
            prediction made the step before (in cells).
        in_range: Whether the object is in range now (closer than R).
    """

    object_id: int
    cell: Cell
    last: Displacement
    following: Displacement
    novelty: float
    in_range: bool


@dataclass
class LearningCounts:
    """Transitions seen and learned in one session so far (SPEC 3.5).

    Attributes:
        in_range: Transitions of objects in range seen: what ``attention`` learns, the
            budget that the controls are held to.
        far: Transitions of the other objects in sensor range seen.
        learned: Transitions learned.
        learned_in_range: Of those, the ones of objects in range (what attention
            would have learned too).
    """

    in_range: int = 0
    far: int = 0
    learned: int = 0
    learned_in_range: int = 0


@dataclass(frozen=True)
class StepTransitions:
    """What a mode chooses from at one step.

    Attributes:
        near: This step's transitions of objects in range.
        far: Those of the other objects in sensor range.
        before: The session's counts before this step.
        rng: The learning stream of the agent (its own, so that no mode shifts the
            agent's tie-breaking).
        novelty_threshold: ``agent.fm_novelty_threshold``.
    """

    near: list[Transition]
    far: list[Transition]
    before: LearningCounts
    rng: np.random.Generator
    novelty_threshold: float


def learn_attention(step: StepTransitions) -> list[Transition]:
    """The paper's rule: the transitions of the objects in range, where attention is.

    Hypothesis: learning where the Attention Controllers watch (the objects the S-AI
    and M-AI are computed of) is what makes the models useful, because those are the
    objects the robot can collide with. Its count is the budget of the controls.
    """
    return step.near


def learn_random(step: StepTransitions) -> list[Transition]:
    """Attention's count of each step, drawn at random among the objects in sensor range.

    Controls for the amount of learning per step. It learns only at steps where some
    object is in range, and then often the very objects attention learns (the other
    objects in sight are few): on fig2 most of what it learns is attention's too, so it
    cannot tell *which* objects matter from *when* learning happens; ``uniform`` and
    ``far`` can.
    """
    pool = step.near + step.far
    budget = len(step.near)
    if budget == 0 or budget == len(pool):
        return pool[:budget]
    drawn = step.rng.choice(len(pool), size=budget, replace=False)
    return [pool[i] for i in sorted(drawn.tolist())]


def learn_uniform(step: StepTransitions) -> list[Transition]:
    """Attention's budget spread evenly over every step and every object in sensor range.

    Each transition in sight is learned with the same chance, whether or not anything
    is in range at that step: the share of the session's transitions in sight that
    attention learned so far, corrected so that the count follows attention's
    (:func:`paced`). Controls for the budget and for its timing: if attention does
    better, *which* objects are learned matters, not how many or when.
    """
    return paced(step, step.near + step.far, step.before.in_range + step.before.far)


def learn_far(step: StepTransitions) -> list[Transition]:
    """Attention's budget spent only on the objects in sensor range but out of range.

    Paced as ``uniform`` (:func:`paced`), from the other objects only: it never learns
    a transition that attention learns. Hypothesis of the control: the objects near the
    robot are not special. A model is kept per object and keyed by cell, so what an
    object does far away is what it does when it crosses the same cells near the robot
    later: in a stationary world ``far`` may do as well as attention, and where it does
    not, the near objects' own transitions are what counts.
    """
    return paced(step, step.far, step.before.far)


def learn_novelty(step: StepTransitions) -> list[Transition]:
    """The transitions whose novelty ``n_o`` is above ``agent.fm_novelty_threshold``.

    ``n_o`` is the S-AI's input: the one-step error of the prediction made the step
    before, ``min(1, error / 2)``, here of any object in sensor range. Hypothesis:
    surprise, not nearness, should start learning (the paper: local attention "detects
    novel states and initiates learning"); it controls for the S-AI's input without the
    attention range. Its budget is not matched but graded: ``n_o`` is 0, 0.5 or 1, so a
    threshold below 0.5 learns every wrong prediction and one of 0.5 or more only those
    2 cells off or more. A right prediction is never learned, so the associabilities
    of its keys only ever see surprises.
    """
    threshold = step.novelty_threshold
    return [t for t in (*step.near, *step.far) if t.novelty > threshold]


def learn_everything(step: StepTransitions) -> list[Transition]:
    """Every transition in sensor range: the upper bound, with no budget."""
    return step.near + step.far


def learn_none(step: StepTransitions) -> list[Transition]:
    """Nothing: the models predict constant velocity forever (the lower bound)."""
    return []


def paced(step: StepTransitions, pool: list[Transition], pool_seen: int) -> list[Transition]:
    """Attention's count of the session taken from ``pool`` at a steady rate.

    Each transition of ``pool`` is learned with the same chance,
    ``min(1, (a / s) * (a / l))``, of the session's counts before this step: ``a`` the
    transitions of objects in range seen (attention's count), ``s`` the transitions of
    the pool's kind seen (``pool_seen``; a share of 1 while none was) and ``l`` those
    learned (a chance of 1 while none was). ``a / s`` is the share of what is in sight
    that attention learns; ``a / l`` corrects it toward attention's count, up while
    behind it and down while ahead, so that the count learned follows attention's
    without waiting for an object in range. Nothing is learned before attention's first.
    """
    seen_in_range, learned = step.before.in_range, step.before.learned
    if not pool or seen_in_range == 0:
        return []
    share = seen_in_range / pool_seen if pool_seen else 1.0
    chance = min(1.0, share * seen_in_range / learned) if learned else 1.0
    if chance >= 1.0:
        return list(pool)
    draws = step.rng.random(len(pool)).tolist()
    return [t for t, draw in zip(pool, draws, strict=True) if draw < chance]


MODES: dict[FmLearning, Callable[[StepTransitions], list[Transition]]] = {
    "attention": learn_attention,
    "random": learn_random,
    "uniform": learn_uniform,
    "far": learn_far,
    "novelty": learn_novelty,
    "everything": learn_everything,
    "none": learn_none,
}
"""Each mode of ``agent.fm_learning`` and the function that chooses its transitions."""


def select(
    mode: FmLearning,
    near: list[Transition],
    far: list[Transition],
    counts: LearningCounts,
    rng: np.random.Generator,
    novelty_threshold: float,
) -> list[Transition]:
    """The transitions ``mode`` learns this step; ``counts`` updated with the step.

    Args:
        mode: ``agent.fm_learning``.
        near: This step's transitions of objects in range.
        far: Those of the other objects in sensor range.
        counts: The session's counts so far (updated here).
        rng: The agent's learning stream.
        novelty_threshold: ``agent.fm_novelty_threshold``.
    """
    chosen = MODES[mode](StepTransitions(near, far, counts, rng, novelty_threshold))
    counts.in_range += len(near)
    counts.far += len(far)
    counts.learned += len(chosen)
    counts.learned_in_range += sum(t.in_range for t in chosen)
    return chosen
