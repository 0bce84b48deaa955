"""One session: the agent acting in the environment through ``env.step``, with its summary."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from attentional.agent.agent import WATCH_STREAM, AttentionalAgent
from attentional.agent.trace import NONE, Trace
from attentional.world.dynamics import World
from attentional.world.env import GridWorldEnv
from attentional.world.grid import Cell

SUMMARY_KEYS = (
    "deliveries",
    "depleted",
    "steps",
    "recharges",
    "switches_to_power",
    "avoidance_activations",
    "collisions_mobj",
    "bumps_sobj",
    "touches_minus",
    "collected_plus",
    "min_energy",
)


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


def run_session(
    env: gym.Env[Any, Any],
    agent: AttentionalAgent,
    seed: int,
    pretrain_steps: int | None = None,
    record_trace: bool = True,
    on_step: Any = None,
    trace_goals: bool = True,
) -> SessionResult:
    """Run one session of the agent in ``env`` until it ends.

    Args:
        env: An env made by ``gymnasium.make("attentional/GridWorld-v0", ...)``.
        agent: The agent (reset here; its forward models persist).
        seed: The env's reset seed.
        pretrain_steps: Forward-model pre-training steps before the session (None: the
            agent's ``forward_model_pretrain_steps``).
        record_trace: Keep the step-by-step trace.
        trace_goals: Keep every goal's indices in it (False: steps and events only).
        on_step: Optional callback ``(env, agent, step_info)`` after each step (live view).
    """
    observation, info = env.reset(seed=seed)
    base = env.unwrapped
    if not isinstance(base, GridWorldEnv):
        raise TypeError(f"run_session needs an attentional/GridWorld-v0 env, not {base!r}")
    agent.reset()
    if pretrain_steps is None:
        pretrain_steps = agent.config.forward_model_pretrain_steps
    if pretrain_steps:
        agent.pretrain(watch_moving_objects(base, pretrain_steps, seed=seed))
    goals = agent.all_goals
    index_of = {id(goal): i for i, goal in enumerate(goals)}
    trace = (
        Trace([g.id for g in goals], [g.name for g in goals], with_goals=trace_goals)
        if record_trace
        else None
    )
    totals = dict.fromkeys(SUMMARY_KEYS, 0)
    totals["min_energy"] = int(observation["energy"][0])
    previous_motor_goal: str | None = None
    avoidance_ids = {goal.id for goal in agent.goals if goal.is_avoidance}
    terminated = truncated = False
    while not (terminated or truncated):
        energy = int(observation["energy"][0])
        position = (int(observation["position"][0]), int(observation["position"][1]))
        carrying = bool(observation["carrying"])
        action = agent.act(observation)
        decision = agent.last_decision
        assert decision is not None
        observation, _, terminated, truncated, info = env.step(action)
        motor_goal = decision.motor_goal.id if decision.motor_goal is not None else None
        if motor_goal in avoidance_ids and previous_motor_goal not in avoidance_ids:
            totals["avoidance_activations"] += 1
        previous_motor_goal = motor_goal
        totals["switches_to_power"] += int(decision.switched)
        totals["collisions_mobj"] += info["collisions_mobj"]
        totals["bumps_sobj"] += info["collisions_sobj"]
        totals["touches_minus"] += int(info["touched_minus"])
        totals["collected_plus"] += int(info["touched_plus"])
        totals["recharges"] += int(info["recharge"])
        totals["min_energy"] = min(totals["min_energy"], int(observation["energy"][0]))
        if trace is not None:
            goal_values = (
                {
                    "action_index": [g.action_index for g in goals],
                    "sensory": [g.sensory for g in goals],
                    "motor": [g.motor for g in goals],
                    "boundary": [g.boundary for g in goals],
                }
                if trace_goals
                else None
            )
            trace.record(
                goal_values,
                motor_goal=_index(index_of, decision.motor_goal),
                motor_leaf=_index(index_of, decision.motor_leaf),
                gripper_leaf=_index(index_of, decision.gripper_leaf),
                action=(int(action[0]), int(action[1])),
                position=position,
                energy=energy,
                carrying=carrying,
                switched=decision.switched,
                suspended=bool(decision.suspended),
                events=info,
            )
        if on_step is not None:
            on_step(base, agent, info)
    totals["deliveries"] = int(info["deliveries"])
    totals["steps"] = int(info["steps"])
    totals["depleted"] = bool(info["depleted"])
    outcome = "depleted" if info["depleted"] else ("success" if terminated else "truncated")
    summary: dict[str, Any] = {"outcome": outcome, **totals}
    return SessionResult(summary, trace)


def _index(index_of: dict[int, int], goal: Any) -> int:
    return NONE if goal is None else index_of[id(goal)]
