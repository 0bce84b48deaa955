"""What a goal's modules see during one decision step."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from attentional.agent.conditions import Situation
from attentional.agent.config import AgentConfig
from attentional.agent.observer import Percept
from attentional.agent.route_planning import HazardCache
from attentional.world.grid import Cell
from attentional.world.layout import Layout


@dataclass
class StepContext:
    """The shared inputs of every goal in one step, made once and never changed.

    What a rule tells the avoid goals (``c'`` and the guide for their ties) is
    not written into the step's context: the rule gives them a context of their
    own that carries it (:meth:`with_intention`). One is made every step, so it is
    a plain dataclass (a frozen one pays for each field it sets);
    ``tests/arbitration/test_step_context.py`` runs every rule on a context that
    refuses every write.

    Attributes:
        percept: The Observer's estimate at this step.
        situation: The percept with the session's facts, for conditions.
        layout: The static map.
        moves: ``(d_row, d_col)`` of each motor action.
        value_maps: Value maps by name (Q tables, states x actions).
        config: The agent's settings.
        rng: The agent's generator (tie-breaking).
        intended: ``c'``: the cell the motor goal that would win without the
            avoid goals intends to enter; None in the context of the goals that
            find it (it is known only once they have competed).
        guide: That goal's action values at its state (breaks ties in avoid maps).
        hazards: The agent's cache of static hazard flags per cell (route planning).
        sensor_range: Half-width of the observation window, cells (the world's
            ``sensor_range``): what the agent can see of the static objects around it.
    """

    percept: Percept
    situation: Situation
    layout: Layout
    moves: tuple[Cell, ...]
    value_maps: Mapping[str, np.ndarray]
    config: AgentConfig
    rng: np.random.Generator
    intended: Cell | None = None
    guide: np.ndarray | None = None
    hazards: HazardCache = field(default_factory=dict)
    sensor_range: int = 5

    def with_intention(self, intended: Cell, guide: np.ndarray | None) -> StepContext:
        """The same step's context for the avoid goals, with ``c'`` and the guide (SPEC 3.3).

        Args:
            intended: ``c'``, the cell the winner without the avoid goals intends to enter.
            guide: Its action values, which break ties in an avoid map (None: no winner).
        """
        return type(self)(
            self.percept,
            self.situation,
            self.layout,
            self.moves,
            self.value_maps,
            self.config,
            self.rng,
            intended=intended,
            guide=guide,
            hazards=self.hazards,
            sensor_range=self.sensor_range,
        )
