"""The measures of the paper's experiments (SPEC 4.1, 4.2), computed from a session's trace.

A *cycle* runs from one PICK at A to the next; the last, unfinished one is
dropped. A *recharge cycle* contains a docking at C (a step that charged).
A cycle's *length* is the number of steps in which the agent's cell changed
(its moves); its *steps* count every step of it, waiting and docking included.
"""

from __future__ import annotations

import itertools
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from attentional.agent.route_planning import STAY
from attentional.world.layout import Layout
from attentional.world.shortest import UNREACHABLE, distances_from


@dataclass(frozen=True)
class Cycle:
    """One transport cycle of a session.

    Attributes:
        start: Step index of the PICK that opens it.
        end: Step index of the PICK that closes it (exclusive).
        length: Steps in it that changed the agent's cell.
        has_recharge: It contains a docking at C.
        waypoints: The terminals in the order it reached them, A first and last
            (``A B C A`` or ``A C B A`` for a recharge cycle).
    """

    start: int
    end: int
    length: int
    has_recharge: bool
    waypoints: tuple[str, ...]

    @property
    def steps(self) -> int:
        """Steps in it, every one counted: moves, waits, bumps and docked steps (SPEC 4.1 v2)."""
        return self.end - self.start


def cycles_of(trace: dict[str, np.ndarray]) -> list[Cycle]:
    """The complete cycles of a trace (SPEC 4.1)."""
    picks = np.flatnonzero(trace["picked"])
    moved = trace["moved"].astype(bool)
    charged = trace["charged"] > 0
    delivered = trace["delivered"].astype(bool)
    cycles = []
    for start, end in itertools.pairwise(picks):
        span = slice(int(start), int(end))
        first_c = _first(charged[span])
        first_b = _first(delivered[span])
        order = ["A"]
        for letter, at in sorted((("B", first_b), ("C", first_c)), key=lambda pair: pair[1]):
            if at < np.inf:
                order.append(letter)
        order.append("A")
        cycles.append(
            Cycle(
                start=int(start),
                end=int(end),
                length=int(moved[span].sum()),
                has_recharge=bool(charged[span].any()),
                waypoints=tuple(order),
            )
        )
    return cycles


def _first(flags: np.ndarray) -> float:
    hits = np.flatnonzero(flags)
    return float(hits[0]) if len(hits) else np.inf


def mean_recharge_cycle_length(cycles: list[Cycle]) -> float | None:
    """Mean length of the recharge cycles, in moves; None when there are none."""
    lengths = [c.length for c in cycles if c.has_recharge]
    return float(np.mean(lengths)) if lengths else None


def mean_recharge_cycle_steps(cycles: list[Cycle]) -> float | None:
    """Mean steps of the recharge cycles, waiting included (SPEC 4.1 v2); None when none."""
    steps = [c.steps for c in cycles if c.has_recharge]
    return float(np.mean(steps)) if steps else None


def steps_per_delivery(steps: int, deliveries: int) -> float | None:
    """A session's steps over its deliveries (SPEC 4.2 v2); None when it delivered nothing."""
    return steps / deliveries if deliveries else None


def homeostatic_deviation(levels: np.ndarray, capacities: Sequence[int]) -> float:
    """A session's homeostatic deviation (SPEC 1.8): how far below full its needs ran.

    The mean over the steps t and the needs i (energy included) of the squared
    shortfall of each level below its capacity, as a share of the capacity:
    ``mean_t mean_i ((cap_i - level_i,t) / cap_i) ** 2``, the levels taken after
    each step. 0 when every need stayed full, 1 when every one was empty at every
    step; squared, so that one need run low weighs more than all of them a little
    down. A one-need world's is its energy's alone.

    Args:
        levels: ``(steps, needs)``: every need's level after each step, energy first.
        capacities: Every need's capacity, in the same order.

    Returns:
        The deviation, 0.0 for a session of no steps.
    """
    levels = np.asarray(levels, dtype=np.float64)
    if levels.size == 0:
        return 0.0
    capacity = np.asarray(capacities, dtype=np.float64)
    shortfall = (capacity - levels) / capacity
    return float(np.mean(shortfall**2))


def dodging_steps(trace: dict[str, np.ndarray], avoiding: Collection[int]) -> int:
    """Steps whose motor is held by an avoid goal (SPEC 4.2 v2).

    Args:
        trace: A session's trace (light or detailed).
        avoiding: Indices of the trace's avoid goals (the tree's ``avoiding``).
    """
    return int(np.count_nonzero(np.isin(trace["motor_goal"], list(avoiding))))


def stays(trace: dict[str, np.ndarray]) -> tuple[int, int]:
    """The robot's waits (SPEC 4.2 v2): ``(with a move open, boxed in)``.

    A wait is a step whose motor action is STAY and which did none of the task's
    work in place (no PICK, no delivery, no charging). It had a move open when the
    trace's ``open_moves`` is above 0 (a move the Move primitive allows at its
    strictest, :func:`~attentional.agent.route_planning.open_moves`), and was boxed
    in when it is 0; a stay whose open moves were not worked out (-1) is neither.
    """
    working = (trace["picked"] > 0) | (trace["delivered"] > 0) | (trace["charged"] > 0)
    waiting = (trace["action"][:, 0] == STAY) & ~working
    opened = trace["open_moves"]
    return int(np.count_nonzero(waiting & (opened > 0))), int(
        np.count_nonzero(waiting & (opened == 0))
    )


_LEGS: dict[tuple[str, int], dict[tuple[str, str], int]] = {}
"""Shortest legs between the terminals, by layout contents and connectivity (per process)."""
_MAX_LAYOUTS = 256
"""Layouts whose legs are kept (the layout study of a comparison uses 20)."""


def terminal_legs(layout: Layout, connectivity: int = 8) -> dict[tuple[str, str], int]:
    """BFS moves between every two terminals: ``{("A", "B"): 47, ...}`` (-1: no path).

    Every session of an experiment runs on a few layouts: three BFS per layout and
    connectivity serve them all.
    """
    key = (layout.content_hash(), connectivity)
    found = _LEGS.get(key)
    if found is None:
        terminals = {"A": layout.terminal_a, "B": layout.terminal_b, "C": layout.terminal_c}
        distances = {t: distances_from(layout, cell, connectivity) for t, cell in terminals.items()}
        found = {(a, b): int(distances[a][terminals[b]]) for a in terminals for b in terminals}
        if len(_LEGS) >= _MAX_LAYOUTS:
            _LEGS.clear()
        _LEGS[key] = found
    return found


def shortest_totals(cycles: list[Cycle], layout: Layout, connectivity: int = 8) -> tuple[int, int]:
    """Sums over the recharge cycles of the BFS-shortest tour length and of the actual length.

    Their quotient is the ratio to the shortest path of SPEC 4.1.
    """
    best = actual = 0
    legs = None
    for cycle in cycles:
        if cycle.has_recharge:
            legs = legs if legs is not None else terminal_legs(layout, connectivity)
            tour = [legs[pair] for pair in itertools.pairwise(cycle.waypoints)]
            if UNREACHABLE in tour:
                raise ValueError(f"no path through {'->'.join(cycle.waypoints)} on {layout.name}")
            best += sum(tour)
            actual += cycle.length
    return best, actual


@dataclass(frozen=True)
class PowerEpisode:
    """One Power Monitor episode of a session (SPEC 3.4, 4.2).

    It opens at a switch (Power Monitor wins the motor while Transport is
    unfinished) and closes at the first later step at which Transport wins the
    motor again, or when the session ends.

    Attributes:
        start: Step of the switch.
        end: Step at which Transport won the motor back (None: still open at the end).
        gained_energy: A charging step or an Obj+ happened within it.
        energy_at_close: The energy when Transport won the motor back (None: open).
        counted: False only for an episode still open when the last delivery ended
            the session (made in parallel); such an episode is neither success nor failure.
        succeeded: Closed by Transport, with energy gained (a counted episode open
            at depletion or truncation failed).
    """

    start: int
    end: int | None
    gained_energy: bool
    energy_at_close: int | None
    counted: bool
    succeeded: bool


def power_episodes(
    trace: dict[str, np.ndarray], transport: int, session_succeeded: bool
) -> list[PowerEpisode]:
    """The Power Monitor episodes of a trace (SPEC 4.2).

    Args:
        trace: A session's trace (light or detailed).
        transport: Index of the goal whose win closes an episode (Transport).
        session_succeeded: The session ended with its last delivery (not depleted, not cut).
    """
    motor = trace["motor_goal"]
    gained = (trace["charged"] > 0) | (trace["touched_plus"] > 0)
    transport_steps = np.flatnonzero(motor == transport)
    episodes = []
    for start in np.flatnonzero(trace["switched"]).tolist():
        later = transport_steps[transport_steps > start]
        end = int(later[0]) if len(later) else None
        stop = end if end is not None else len(motor)
        has_gain = bool(gained[start:stop].any())
        counted = end is not None or not session_succeeded
        episodes.append(
            PowerEpisode(
                start=int(start),
                end=end,
                gained_energy=has_gain,
                energy_at_close=int(trace["energy"][end]) if end is not None else None,
                counted=counted,
                succeeded=end is not None and has_gain,
            )
        )
    return episodes


def handovers(trace: dict[str, np.ndarray], transport: int, power: int) -> int:
    """Steps at which the motor passes between Transport and Power Monitor, either way.

    Steps held by any other goal (Collision-Avoidance) in between are skipped (SPEC 3.4).
    """
    motor = trace["motor_goal"]
    held = motor[(motor == transport) | (motor == power)]
    return int(np.count_nonzero(held[1:] != held[:-1]))


def switching_measures(
    trace: dict[str, np.ndarray],
    transport: int,
    power: int,
    outcome: str,
    full_energy: float,
) -> dict[str, int | bool]:
    """The per-session switching measures of SPEC 4.2 (v2).

    Args:
        trace: The session's trace.
        transport: Index of Transport in the trace's goals.
        power: Index of Power Monitor.
        outcome: The session's outcome (``success``, ``depleted`` or ``truncated``).
        full_energy: The energy at or above which an episode closed "full" (0.9 Emax).

    Returns:
        ``power_episodes`` (counted ones), ``episodes_succeeded``, ``episodes_uncounted``,
        ``episodes_full``, ``handovers`` and ``switch_success``: at least one counted
        episode, all of them successful, and the robot never depleted.
    """
    episodes = power_episodes(trace, transport, outcome == "success")
    counted = [e for e in episodes if e.counted]
    succeeded = sum(e.succeeded for e in counted)
    full = sum(e.energy_at_close is not None and e.energy_at_close >= full_energy for e in counted)
    return {
        "power_episodes": len(counted),
        "episodes_succeeded": succeeded,
        "episodes_uncounted": len(episodes) - len(counted),
        "episodes_full": full,
        "handovers": handovers(trace, transport, power),
        "switch_success": bool(counted) and succeeded == len(counted) and outcome != "depleted",
    }


def pooled_ratio(best: np.ndarray, current: np.ndarray) -> float:
    """Fig. 3's headline ratio (SPEC 4.1 v2): the mean of the best lengths over the mean of these.

    Args:
        best: Per simulation, the best (exact) run's mean recharge-cycle length.
        current: The same simulations' mean recharge-cycle length at this level.
    """
    return float(np.mean(best) / np.mean(current))


def bootstrap_interval(
    values: np.ndarray, rng: np.random.Generator, resamples: int = 10_000, level: float = 0.95
) -> tuple[float, float]:
    """A percentile bootstrap interval of the mean (NaN, NaN for no values)."""
    values = np.asarray(values, dtype=np.float64)
    if values.size == 0:
        return float("nan"), float("nan")
    picks = rng.integers(0, values.size, size=(resamples, values.size))
    means = values[picks].mean(axis=1)
    return _percentiles(means, level)


def bootstrap_pooled_ratio(
    best: np.ndarray,
    current: np.ndarray,
    rng: np.random.Generator,
    resamples: int = 10_000,
    level: float = 0.95,
) -> tuple[float, float]:
    """A percentile bootstrap interval of :func:`pooled_ratio`, resampling simulations."""
    best = np.asarray(best, dtype=np.float64)
    current = np.asarray(current, dtype=np.float64)
    if best.size == 0:
        return float("nan"), float("nan")
    picks = rng.integers(0, best.size, size=(resamples, best.size))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratios = best[picks].mean(axis=1) / current[picks].mean(axis=1)
    # A resample whose denominators are all 0 has no ratio: it is left out, as in
    # paired_difference (none left: no interval).
    ratios = ratios[np.isfinite(ratios)]
    if ratios.size == 0:
        return float("nan"), float("nan")
    return _percentiles(ratios, level)


def _percentiles(means: np.ndarray, level: float) -> tuple[float, float]:
    tail = (1.0 - level) / 2.0
    low, high = np.quantile(means, [tail, 1.0 - tail])
    return float(low), float(high)


@dataclass(frozen=True)
class PairedMeasure:
    """A measure of a set of sessions that two rows compare pair by pair (same seeds).

    The measure is ``scale * sum(numerator) / sum(denominator)`` over the sessions
    (pooled, as collisions per 1000 steps), or the mean of ``numerator`` when there
    is no denominator. A session whose value is None (no recharge cycle, say) leaves
    its pair out.

    Attributes:
        name: Its key in summaries (``collisions_per_1000_steps``).
        label: Its heading in tables.
        numerator: The session row's field summed (or averaged).
        denominator: The field it is divided by, summed (None: a mean).
        scale: The factor on the ratio (1000 for "per 1000 steps").
    """

    name: str
    label: str
    numerator: str
    denominator: str | None = None
    scale: float = 1.0

    def pairs(
        self, reference: list[dict[str, Any]], rows: list[dict[str, Any]]
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(2, n, parts)`` arrays of the pairs both of whose sessions have a value.

        ``parts`` is 2 (numerator, denominator) for a pooled measure, else 1.
        """
        fields = [self.numerator] + ([] if self.denominator is None else [self.denominator])
        kept = [
            (ref, row)
            for ref, row in zip(reference, rows, strict=True)
            if all(ref[f] is not None and row[f] is not None for f in fields)
        ]
        shape = (len(kept), len(fields))
        first = np.array([[ref[f] for f in fields] for ref, _ in kept], dtype=np.float64)
        second = np.array([[row[f] for f in fields] for _, row in kept], dtype=np.float64)
        return first.reshape(shape), second.reshape(shape)

    def of(self, parts: np.ndarray) -> np.ndarray:
        """The measure of ``parts`` (``(..., n, parts)``) over its sessions axis."""
        if self.denominator is None:
            return parts[..., 0].mean(axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):  # no steps: no ratio (NaN)
            return self.scale * parts[..., 0].sum(axis=-1) / parts[..., 1].sum(axis=-1)


PAIRED_MEASURES = (
    PairedMeasure(
        "collisions_per_1000_steps", "coll / 1000 steps", "collisions_mobj", "steps", 1000.0
    ),
    PairedMeasure("steps", "steps", "steps"),
    PairedMeasure("deliveries", "deliveries", "deliveries"),
)
"""The measures every comparison table gives paired differences of, in table order."""

BENCHMARK_MEASURES = (
    PairedMeasure("survived", "survived", "survived"),
    PairedMeasure("deliveries", "deliveries", "deliveries"),
    PairedMeasure("steps", "steps", "steps"),
    PairedMeasure("homeostatic_deviation", "homeo. dev.", "homeostatic_deviation"),
    PairedMeasure(
        "collisions_per_1000_steps", "coll / 1000 steps", "collisions_mobj", "steps", 1000.0
    ),
)
"""The benchmark's measures (SPEC 5.2), in table order: each row's means and paired
differences; ``survived`` is 1 for a session no need's depletion ended."""


def paired_difference(
    measure: PairedMeasure,
    reference: list[dict[str, Any]],
    rows: list[dict[str, Any]],
    rng: np.random.Generator,
    resamples: int = 10_000,
    level: float = 0.95,
) -> tuple[float, float, float, int]:
    """A row's measure less the reference row's over the same seeds, and its interval.

    ``reference[i]`` and ``rows[i]`` are sessions of the same seed (the same world and
    value maps); the percentile bootstrap resamples seeds, both rows' sessions of a
    drawn seed together, so that what the seeds share cancels out.

    Returns:
        ``(difference, low, high, pairs)``; NaN for the three numbers with no pair.
    """
    first, second = measure.pairs(reference, rows)
    n = len(first)
    if n == 0:
        return float("nan"), float("nan"), float("nan"), 0
    with np.errstate(invalid="ignore"):
        difference = float(measure.of(second) - measure.of(first))
        picks = rng.integers(0, n, size=(resamples, n))
        resampled = measure.of(second[picks]) - measure.of(first[picks])
    resampled = resampled[~np.isnan(resampled)]
    if resampled.size == 0:
        return difference, float("nan"), float("nan"), n
    low, high = _percentiles(resampled, level)
    return difference, low, high, n
