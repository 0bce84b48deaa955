"""The Observer: the agent's estimate of the world from its observations (SPEC 3.2, 3.5).

It tracks the moving objects in sensor range, feeds the forward models the
transitions that ``agent.fm_learning`` selects (SPEC 3.5: by default those of
the objects in range, where attention is), predicts their next cells, and
remembers which static objects it has seen and which Obj+ it believes
charged. The static layout is known (the value maps were trained on it);
everything that changes is learned from observations only.
"""

from __future__ import annotations

from bisect import bisect_left, bisect_right
from dataclasses import dataclass, field
from typing import Any, NamedTuple, get_args

import numpy as np

from attentional.agent.attention import novelty_of_error, novelty_of_moving
from attentional.agent.config import FmLearning
from attentional.agent.fm_learning import LearningCounts, Transition, select
from attentional.agent.forward_models import Displacement, ForwardModelBank
from attentional.world.grid import Cell
from attentional.world.layout import Layout
from attentional.world.objects import CellKind, ObservedClass


class TrackedObject(NamedTuple):
    """A moving object as the agent sees it at one step.

    Attributes:
        id: The object's id.
        cell: Where it is now, ``p_o(t)``.
        last_displacement: Its last observed move, or None when not seen the step before.
        predicted_next: ``p̂_o(t+1)``, the forward model's prediction.
        novelty: ``n_o`` of SPEC 3.3 (only meaningful when in range).
        in_range: Closer than R to the agent.
        prediction_error: ``|p_o(t) - p̂_o(t)|_inf`` in cells, against the prediction
            made the step before; None when it was not seen the step before.
    """

    id: int
    cell: Cell
    last_displacement: Displacement | None
    predicted_next: Cell
    novelty: float
    in_range: bool
    prediction_error: int | None = None


@dataclass(eq=False)
class Percept:
    """What the agent knows at one step: its own state and its estimate of the world.

    Every goal reads it and none changes it. One is made every step, so it is a plain
    dataclass (a frozen one pays for each field it sets).

    Attributes:
        step: Steps since the session started.
        cell: The agent's cell.
        energy: Its energy.
        carrying: Whether it carries the item.
        deliveries: Deliveries so far.
        moving: The moving objects in sensor range.
        new_static: Static objects in range observed for the first time, by kind.
        charged_plus: Obj+ cells believed charged.
        needs: The levels of the needs beside energy (``world.needs``), in that order;
            empty in a world with energy alone.
        moving_novelty: The largest novelty ``n_o`` of the moving objects in range (0 when
            none); worked out from :attr:`moving`.
        predicted: Cells predicted occupied by a moving object at ``t + 1``; worked out
            from :attr:`moving`.
    """

    step: int
    cell: Cell
    energy: int
    carrying: bool
    deliveries: int
    moving: tuple[TrackedObject, ...]
    new_static: dict[CellKind, tuple[Cell, ...]]
    charged_plus: frozenset[Cell]
    needs: tuple[int, ...] = ()
    moving_novelty: float = field(init=False)
    predicted: frozenset[Cell] = field(init=False)

    def __post_init__(self) -> None:
        # Every goal reads these each step: worked out once, here.
        novelty = 0.0
        predicted = []
        for obj in self.moving:
            predicted.append(obj.predicted_next)
            if obj.in_range and obj.novelty > novelty:
                novelty = obj.novelty
        self.moving_novelty = novelty
        self.predicted = frozenset(predicted)

    @property
    def prediction_errors(self) -> tuple[float, ...]:
        """One-step errors ``|p_o(t) - p̂_o(t)|_inf`` of the objects in range, in cells.

        Only objects seen the step before had a prediction; in the order of :attr:`moving`.
        """
        return tuple(
            float(obj.prediction_error)
            for obj in self.moving
            if obj.in_range and obj.prediction_error is not None
        )


_STATIC_KINDS = (CellKind.SOBJ, CellKind.PLUS, CellKind.MINUS)


@dataclass
class Observer:
    """Builds a :class:`Percept` from each observation and trains the forward models.

    A transition of an object is learned at the step it completes: the object was
    seen at ``t - 2`` and ``t - 1`` (so its last displacement at ``t - 1`` is known)
    and is seen now; it is "in range" when it is closer than R now, where its
    novelty ``n_o`` feeds the S-AI (SPEC 3.3).

    Args:
        layout: The static map.
        models: The forward models it trains (the agent's, kept across sessions).
        rng: The agent's learning stream: the modes that draw (``random``, ``uniform``,
            ``far``) draw from it.
        attention_range: R (objects at Chebyshev distance below R are in range).
        learning: ``agent.fm_learning`` of SPEC 3.5 (:mod:`attentional.agent.fm_learning`).
        novelty_threshold: ``agent.fm_novelty_threshold``.
        counts: The transitions seen and learned this session (a new Observer, a new
            session).
    """

    layout: Layout
    models: ForwardModelBank
    rng: np.random.Generator
    attention_range: int = 3
    learning: FmLearning = "attention"
    novelty_threshold: float = 0.0
    counts: LearningCounts = field(default_factory=LearningCounts)
    step: int = 0
    _tracked: dict[int, TrackedObject] = field(default_factory=dict)
    _seen_ids: set[int] = field(default_factory=set)
    _charged: dict[Cell, bool] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.rng, np.random.Generator):
            raise TypeError(f"the Observer needs the agent's numpy Generator, not {self.rng!r}")
        if self.learning not in get_args(FmLearning):
            raise ValueError(f"fm_learning is {self.learning!r}, not one of {get_args(FmLearning)}")
        self._charged = {cell: True for cell in self.layout.plus_cells}
        self._charged_plus = frozenset(self._charged)
        # Per grid row, the sorted columns of its static objects not seen yet this session (a
        # window is a few row slices; an object leaves its row's list when first seen).
        self._unseen_columns: list[list[int]] = [[] for _ in range(self.layout.num_rows)]
        for kind in _STATIC_KINDS:
            for r, c in self.layout.cells_of(kind):
                self._unseen_columns[r].append(c)
        for columns in self._unseen_columns:
            columns.sort()
        self._all_seen_from: set[Cell] = set()

    def observe(self, observation: dict[str, Any]) -> Percept:
        """Update the estimate with one observation of the env and return the percept."""
        row, col = np.asarray(observation["position"]).tolist()
        here = (row, col)
        window = np.asarray(observation["window"])
        radius = window.shape[0] // 2
        reach = self.attention_range - 1
        slots = observation["mobj_mask"].nonzero()[0]
        ids = observation["mobj_ids"].take(slots).tolist()
        cells = observation["mobj_positions"].take(slots, axis=0).tolist()

        # What each object did since the step before, and what it tells the models.
        now: list[tuple[int, Cell, Displacement | None, float, bool, int | None]] = []
        near: list[Transition] = []  # of objects in range
        far: list[Transition] = []  # of the others in sensor range
        tracked, seen_ids = self._tracked, self._seen_ids
        for object_id, (r, c) in zip(ids, cells, strict=True):
            cell = (r, c)
            in_range = -reach <= r - row <= reach and -reach <= c - col <= reach
            previous = tracked.get(object_id)
            last: Displacement | None = None
            error: int | None = None
            if previous is not None:
                p_row, p_col = previous.predicted_next
                error = max(abs(r - p_row), abs(c - p_col))
                novelty = novelty_of_error(error)
                before = previous.cell
                last = (r - before[0], c - before[1])
                if previous.last_displacement is not None:
                    transition = Transition(
                        object_id, before, previous.last_displacement, last, novelty, in_range
                    )
                    (near if in_range else far).append(transition)
            else:
                novelty = novelty_of_moving(cell, None, seen_before=object_id in seen_ids)
                seen_ids.add(object_id)
            now.append((object_id, cell, last, novelty, in_range, error))
        # Each object makes at most one transition per step: the order of learning is free.
        chosen = select(self.learning, near, far, self.counts, self.rng, self.novelty_threshold)
        for t in chosen:
            self.models.learn(t.object_id, t.cell, t.last, t.following)

        moving: list[TrackedObject] = []
        self._tracked = tracked = {}
        for object_id, cell, last, novelty, in_range, error in now:
            predicted_next = self.models.model(object_id).predict(cell, last)
            obj = TrackedObject(object_id, cell, last, predicted_next, novelty, in_range, error)
            moving.append(obj)
            tracked[object_id] = obj

        # Static objects seen for the first time. Once every static object around a
        # cell has been seen, the cell is skipped for the rest of the session.
        new_static: dict[CellKind, tuple[Cell, ...]] = dict.fromkeys(_STATIC_KINDS, ())
        if here not in self._all_seen_from:
            for r in range(max(0, row - radius), min(self.layout.num_rows, row + radius + 1)):
                columns = self._unseen_columns[r]
                if not columns:
                    continue
                first = bisect_left(columns, col - radius)
                end = bisect_right(columns, col + radius, first)
                if first == end:
                    continue
                for c in columns[first:end]:
                    if -reach <= r - row <= reach and -reach <= c - col <= reach:
                        kind = self.layout.kind_at((r, c))
                        new_static[kind] = (*new_static[kind], (r, c))
                del columns[first:end]
            self._all_seen_from.add(here)
        for cell, was_charged in self._charged.items():
            d_row, d_col = cell[0] - row, cell[1] - col
            if -radius <= d_row <= radius and -radius <= d_col <= radius:
                seen_class = int(window[d_row + radius, d_col + radius])
                if seen_class != ObservedClass.MOBJ and was_charged != (
                    seen_class == ObservedClass.PLUS
                ):
                    self._charged[cell] = not was_charged
                    self._charged_plus = frozenset(c for c, on in self._charged.items() if on)
        percept = Percept(
            step=self.step,
            cell=here,
            energy=int(observation["energy"][0]),
            carrying=bool(observation["carrying"]),
            deliveries=int(observation["deliveries"]),
            moving=tuple(moving),
            new_static=new_static,
            charged_plus=self._charged_plus,
            needs=tuple(observation["needs"].tolist()) if "needs" in observation else (),
        )
        self.step += 1
        return percept
