"""Decision time per step of each compared rule (SPEC 5.1), wall-clock, after the runs.

Measured in the comparison's own process on the first ``compare.timing_simulations``
simulations with the exact value maps (``ppo``: its policy): machine-dependent,
so apart from the records and outside the same-bytes guarantee.
"""

from __future__ import annotations

import time
from typing import Any

from attentional.attentional_agent import AttentionalAgent
from attentional.baselines.agent import PpoAgent
from attentional.baselines.policy import load_policy
from attentional.experiments.compare_plan import PPO, study_rules, with_rule
from attentional.learning.joint import JOINT
from attentional.learning.training import ValueMaps
from attentional.sessions.config import ExperimentConfig
from attentional.sessions.session import run_session
from attentional.sessions.simulation import _layout, session_env, session_tree


class TimedAgent(AttentionalAgent):
    """The agent, with the wall-clock time of each decision (observe, evaluate, decide) kept."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.decision_seconds: list[float] = []

    def act(self, observation: dict[str, Any]) -> Any:
        """The agent's :meth:`~AttentionalAgent.act`, timed."""
        started = time.perf_counter()
        result = super().act(observation)
        self.decision_seconds.append(time.perf_counter() - started)
        return result


class TimedPpoAgent(PpoAgent):
    """The PPO policy's agent, timed as :class:`TimedAgent` (its network's input included)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.decision_seconds: list[float] = []

    def act(self, observation: dict[str, Any]) -> Any:
        """The agent's :meth:`~PpoAgent.act`, timed."""
        started = time.perf_counter()
        result = super().act(observation)
        self.decision_seconds.append(time.perf_counter() - started)
        return result


def time_decisions(config: ExperimentConfig, exact: ValueMaps) -> dict[str, list[float]]:
    """Seconds per decision of every rule on the first ``compare.timing_simulations`` simulations.

    The rules are those the default study runs (``joint`` not when its table is too large
    to make). ``exact``: the layout's exact value maps, with the ``joint`` table when that
    rule runs (``ppo``: its policy). In this process, the rules taking turns
    simulation by simulation so that a change in the machine's load falls on all of them.
    """
    count = min(config.compare.timing_simulations, config.experiment.simulations)
    if count == 0:
        return {}
    layout = _layout(config.experiment.layout)
    tree = session_tree(config)
    with_joint = dict(exact)
    exact_maps = {name: q for name, q in exact.items() if name != JOINT}
    policy = None
    if config.compare.ppo_model is not None:
        policy = load_policy(config.compare.ppo_model, layout, config.world)
    rules = study_rules(config, "default")
    times: dict[str, list[float]] = {rule: [] for rule in rules}
    for index in range(count):
        seed = config.experiment.seed + index
        for rule in rules:
            env = session_env(config)
            agent: TimedAgent | TimedPpoAgent
            if rule == PPO:
                assert policy is not None
                agent = TimedPpoAgent(
                    layout, exact_maps, policy, tree=tree, config=config.agent,
                    world=config.world, seed=seed,
                )  # fmt: skip
            else:
                agent = TimedAgent(
                    layout,
                    with_joint if rule == JOINT else exact_maps,
                    tree=tree,
                    config=with_rule(config, rule).agent,
                    world=config.world,
                    seed=seed,
                )
            run_session(env, agent, seed=seed, record_trace=False)
            times[rule].extend(agent.decision_seconds)
    return times
