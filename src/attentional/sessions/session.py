"""One session: the agent acting in the environment through ``env.step``, with its summary."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from attentional.agent.route_planning import STAY, HazardCache, open_moves
from attentional.attentional_agent import WATCH_STREAM, AttentionalAgent
from attentional.sessions.metrics import homeostatic_deviation
from attentional.sessions.trace import NONE, Trace
from attentional.world.dynamics import World
from attentional.world.env import GridWorldEnv
from attentional.world.grid import Cell

SUMMARY_KEYS = (
    "deliveries",
    "depleted",
    "depleted_need",
    "steps",
    "recharges",
    "switches_to_power",
    "avoidance_activations",
    "collisions_mobj",
    "bumps_sobj",
    "touches_minus",
    "collected_plus",
    "min_energy",
    "homeostatic_deviation",
    "predictions",
    "prediction_error_sum",
    "fm_in_range",
    "fm_learned",
    "fm_learned_in_range",
)
"""A session's counts and measures. ``depleted_need`` names the need whose end ended it
(``"energy"``, a ``world.needs`` name, or ``""``), ``homeostatic_deviation`` is SPEC 1.8's
(:func:`~attentional.sessions.metrics.homeostatic_deviation`, energy alone in a one-need
world). The last three are its forward-model learning (SPEC 3.5): the transitions of
objects in range the robot saw (what ``attention`` learns: the budget), the transitions
its models learned, and of those the ones of objects in range."""


@dataclass
class SessionResult:
    """What a session produced.

    Attributes:
        summary: Counts of SPEC 4.2 (the keys of :data:`SUMMARY_KEYS` and ``outcome``).
        trace: The step-by-step record (None when not recorded).
    """

    summary: dict[str, Any]
    trace: Trace | None


def watch_moving_objects(env: GridWorldEnv, steps: int, seed: int) -> dict[int, list[Cell]]:
    """Watch every moving object of the env's session for ``steps`` steps (SPEC 3.5 pre-training).

    A copy of the session's moving objects runs from their starting cells
    with its own generator (the watch stream of ``seed``), so the watch does
    not touch the session's randomness.
    """
    world = env.world
    if world is None:
        raise RuntimeError("reset the environment before watching it")
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(WATCH_STREAM,)))
    copy = World(env.layout, world.moving_objects, env.config, rng)
    watched = {
        obj.id: [cell] for obj, cell in zip(copy.moving_objects, copy.mobj_cells, strict=True)
    }
    for _ in range(steps):
        copy.step(0, 0)  # the robot stays at A, where no moving object goes
        for obj, cell in zip(copy.moving_objects, copy.mobj_cells, strict=True):
            watched[obj.id].append(cell)
    return watched


class ExperienceChain:
    """One robot gaining experience in the world of a seed, step after step (SPEC 3.5).

    The robot acts in sessions of that world, one after another, each from its start
    state (the last one cut where the steps run out); what its forward models and
    associabilities learn is kept from one to the next. Experience adds up:
    ``advance(50)`` then ``advance(100)`` leaves the robot ``advance(100)`` does.

    Args:
        env: The chain's own env (not the one of the counted sessions).
        agent: The robot; the chain acts with it and changes it.
        seed: The world's seed.
    """

    def __init__(self, env: gym.Env[Any, Any], agent: AttentionalAgent, seed: int) -> None:
        self.env, self.agent, self.seed = env, agent, seed
        self.steps = 0
        self._observation: Any = None

    def advance(self, steps: int) -> None:
        """Act until ``steps`` steps of experience have been gained in all."""
        while self.steps < steps:
            if self._observation is None:
                self._observation, _ = self.env.reset(seed=self.seed)
                self.agent.reset()
            action, _ = self.agent.act(self._observation)
            self._observation, _, terminated, truncated, _ = self.env.step(action)
            self.steps += 1
            if terminated or truncated:
                self._observation = None


def run_session(
    env: gym.Env[Any, Any],
    agent: AttentionalAgent,
    seed: int,
    pretrain_steps: int | None = None,
    record_trace: bool = True,
    on_step: Any = None,
    detailed_trace: bool = True,
) -> SessionResult:
    """Run one session of the agent in ``env`` until it ends.

    Args:
        env: An env made by ``gymnasium.make("attentional/GridWorld-v0", ...)``.
        agent: The agent (reset here; its forward models persist).
        seed: The env's reset seed.
        pretrain_steps: Forward-model pre-training steps before the session (None: the
            agent's ``forward_model_pretrain_steps``).
        record_trace: Keep the step-by-step trace (the cycle measures need one).
        detailed_trace: Keep every goal's indices and the moving objects in it (False:
            steps and events only, cheaper).
        on_step: Optional callback ``(env, agent, decision, info)`` after each step (live view).
    """
    observation, info = env.reset(seed=seed)
    base = env.unwrapped
    if not isinstance(base, GridWorldEnv):
        raise TypeError(f"run_session needs an attentional/GridWorld-v0 env, not {base!r}")
    world = base.world
    assert world is not None  # reset above
    agent.reset()
    if pretrain_steps is None:
        pretrain_steps = agent.config.forward_model_pretrain_steps
    if pretrain_steps:
        agent.pretrain(watch_moving_objects(base, pretrain_steps, seed=seed))
    trace = (
        Trace(
            agent.tree,
            base.layout,
            mobj_ids=tuple(obj.id for obj in world.moving_objects),
            rule=agent.rule.name,
            detailed=detailed_trace,
            needs=base.config.needs,
            max_energy=base.config.max_energy,
        )
        if record_trace
        else None
    )
    totals: dict[str, Any] = dict.fromkeys(SUMMARY_KEYS, 0)
    has_needs = bool(base.config.needs)
    levels = _levels(observation, has_needs)
    energy = levels[0]
    totals["min_energy"] = energy
    levels_after: list[tuple[int, ...]] = []  # every need's level after each step, energy first
    previous_motor_goal: str | None = None
    avoidance_ids = {goal.id for goal in agent.tree.avoiding}
    hazards: HazardCache = {}
    terminated = truncated = False
    while not (terminated or truncated):
        row, col = np.asarray(observation["position"]).tolist()
        state = ((row, col), energy, bool(observation["carrying"]))
        mobj_cells = list(world.mobj_cells) if trace is not None and detailed_trace else None
        action, decision = agent.act(observation)
        observation, _, terminated, truncated, info = env.step(action)
        levels_before, levels = levels, _levels(observation, has_needs)
        levels_after.append(levels)
        motor_goal = decision.motor_goal
        if motor_goal in avoidance_ids and previous_motor_goal not in avoidance_ids:
            totals["avoidance_activations"] += 1
        previous_motor_goal = motor_goal
        totals["switches_to_power"] += int(decision.switched)
        totals["collisions_mobj"] += info["collisions_mobj"]
        totals["bumps_sobj"] += info["collisions_sobj"]
        totals["touches_minus"] += int(info["touched_minus"])
        totals["collected_plus"] += int(info["touched_plus"])
        totals["recharges"] += int(info["recharge"])
        energy = levels[0]
        totals["min_energy"] = min(totals["min_energy"], energy)
        if decision.percept is not None:
            errors = decision.percept.prediction_errors
            totals["predictions"] += len(errors)
            totals["prediction_error_sum"] += sum(errors)
        if trace is not None:
            # On a stay, the moves that were open to it by its own predictions: a wait it
            # chose, or one it was boxed into. Not worked out on the other steps (cheaper).
            opened = NONE
            if decision.motor_action == STAY and decision.percept is not None:
                opened = open_moves(decision.percept, agent.moves, agent.layout, hazards)
            trace.record(agent.tree, decision, state, info, mobj_cells, opened, levels_before[1:])
        if on_step is not None:
            on_step(base, agent, decision, info)
    learning = agent.observer.counts
    totals["fm_in_range"] = learning.in_range
    totals["fm_learned"] = learning.learned
    totals["fm_learned_in_range"] = learning.learned_in_range
    totals["deliveries"] = int(info["deliveries"])
    totals["steps"] = int(info["steps"])
    totals["depleted"] = bool(info["depleted"])
    totals["depleted_need"] = str(info["depleted_need"])
    capacities = base.config.capacities
    totals["homeostatic_deviation"] = homeostatic_deviation(
        np.array(levels_after, dtype=np.int64).reshape(len(levels_after), len(capacities)),
        capacities,
    )
    outcome = "depleted" if info["depleted"] else ("success" if terminated else "truncated")
    summary: dict[str, Any] = {"outcome": outcome, **totals}
    return SessionResult(summary, trace)


def _levels(observation: dict[str, Any], has_needs: bool) -> tuple[int, ...]:
    """Every need's level in ``observation``: energy, then those of ``world.needs``."""
    energy = int(observation["energy"][0])
    if not has_needs:
        return (energy,)
    return (energy, *(int(level) for level in observation["needs"]))
