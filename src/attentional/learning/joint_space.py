"""The joint table's states: their numbering, the bins of every need's level, its size (SPEC 5).

**States.** The energy's ``bin = min(num_bins - 1, E // bin_width)``
(``min(19, E // 50)`` by default). In a world with needs beside energy
(``world.needs``) each need's level is binned the same way, in as many bins,
of ``ceil(capacity / num_bins)`` units each [ours] (30 for a capacity of 600);
the bins of all needs make one *level index*, energy's the most significant
digit: ``L = ((b_energy * num_bins + b_1) * num_bins + b_2) ...`` (``L`` is the
energy's bin in a world with energy alone). *Docked* means the step before
started and ended on a station (C, or a need's station: the agent has charged
or restored at least once in this stay), so it only exists on the stations. The
undocked states are numbered ``(L * 2 + carrying) * num_cells + cell``, the
docked ones follow: ``num_levels * 2 * num_cells + (station * num_levels + L) * 2
+ carrying``, the stations numbered C first, then each need's in ``world.needs``
order. No state is docked off a station (with the flag on every cell, half the
states would be impossible and so would half the exploring starts); the few that
exist but cannot happen (static-object cells, docked below what one charging
step reaches) are never started from.

**Levels as a coarse state.** The state holds the bins, not the levels, so a
bin changes stochastically: each level is taken as uniform over its bin's
values (1 .. width-1 in bin 0, since 0 is depletion; width * (bins - 1) ..
capacity in the last), independently of the others, the world's rules of SPEC
1.3, 1.5 and 1.8 are applied to each value (entering Obj-, charging on C or
restoring on a need's station, then the step's cost), and the next bin's
probability is the share of values that land in it. A move costing 1 thus
leaves an energy bin with probability 1/50 (the expected 50 moves per bin),
entering an Obj- with 11/50, a charging step gains two bins. The outcomes of a
step are every combination of the needs' outcomes, with the product of their
probabilities, so they multiply with the needs. The exact table is optimal for
this binned MDP; the rule acts on the bins of the true levels.

**Size.** The states grow as ``num_bins`` to the power of the number of needs,
and the outcomes multiply with them; :func:`joint_table_bytes` counts what
making the table takes and :func:`joint_refusal` refuses, in one line and before
anything is allocated, a table above :data:`JOINT_MAX_BYTES`. Measured on a 30 x 50
generated layout (``generated:0``, with W, F and H put on three of its free cells)
with the needs' defaults (capacity 600, so 20 bins of 30 units; 1 a step):

| needs | states | x actions x outcomes | to make |
|---|---|---|---|
| 1 (energy alone) | 60,040 | 27 x 3 | 0.48 GiB |
| 2 (energy, water) | 1,201,600 | 27 x 6 | 19 GiB |
| 3 | 24,048,000 | 27 x 12 | 762 GiB |
| 4 | 481,280,000 | 27 x 24 | 30,497 GiB |

Each need multiplies the states by 20 (its bins) and the outcomes by 2 (its level
stays in its bin or leaves it), the bytes by 40: beyond energy alone no table of
such a layout is made (a 5 x 15 layout with energy and water, 20 bins each: 61,600
states x 27 x 6, 0.98 GiB by the count, 0.84 GiB measured at its peak, 90 bytes per
entry).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache
from itertools import product

import numpy as np

from attentional.learning.joint import JointConfig
from attentional.world.config import WorldConfig
from attentional.world.grid import NUM_GRIPPER_ACTIONS, Cell, moves
from attentional.world.layout import Layout, check_stations
from attentional.world.objects import BUMP_REWARD, CELL_OBJECTS, CHARGE_REWARD, DELIVERY_REWARD


@dataclass(frozen=True)
class LevelBins:
    """How one need's level (the energy's, or another's) is binned and changes in the joint MDP.

    Attributes:
        capacity: Its largest level.
        width: Units per bin (the last bin holds everything above).
        num_bins: Its bins.
        restore_rate: What a step on its station adds.
        threshold: A stay's first restoring step earns its station's reward when the stay
            starts below this level.
    """

    capacity: int
    width: int
    num_bins: int
    restore_rate: int
    threshold: float

    def bin_of(self, level: int) -> int:
        """The bin of a level: ``min(num_bins - 1, level // width)``."""
        return min(self.num_bins - 1, max(0, level) // self.width)


@dataclass(frozen=True)
class JointSpace:
    """The joint table's states on one layout and world (see the module docstring).

    Attributes:
        num_cols: Columns of the layout.
        num_cells: Cells of the layout.
        levels: How each need's level is binned, energy first, then ``world.needs``.
        stations: Where each need is restored: C, then each need's station.
        station_rewards: The reward of the first restoring step of a stay on each station.
    """

    num_cols: int
    num_cells: int
    levels: tuple[LevelBins, ...]
    stations: tuple[Cell, ...]
    station_rewards: tuple[float, ...]

    @property
    def num_bins(self) -> int:
        """Bins per need."""
        return self.levels[0].num_bins

    @property
    def num_levels(self) -> int:
        """Level indices: ``num_bins`` to the power of the number of needs."""
        return self.num_bins ** len(self.levels)

    @property
    def num_states(self) -> int:
        """Rows of the table: every (cell, carrying, level index), then the docked ones."""
        return (self.num_cells + len(self.stations)) * 2 * self.num_levels

    def level_index(self, levels: Sequence[int]) -> int:
        """The level index of every need's level (energy first, then ``world.needs``)."""
        index = 0
        for level, bins in zip(levels, self.levels, strict=True):
            index = index * bins.num_bins + bins.bin_of(level)
        return index

    def bins_of(self, index: int) -> tuple[int, ...]:
        """Each need's bin of a level index (inverse of :meth:`level_index` on bins)."""
        found = []
        for bins in reversed(self.levels):
            index, b = divmod(index, bins.num_bins)
            found.append(b)
        return tuple(reversed(found))

    def state_at(self, cell: Cell, carrying: bool, index: int, docked: bool) -> int:
        """The state of a situation with its level index ``index``."""
        if docked and cell in self.stations:
            station = self.stations.index(cell)
            first = self.num_levels * 2 * self.num_cells
            return first + (station * self.num_levels + index) * 2 + int(carrying)
        return (index * 2 + int(carrying)) * self.num_cells + cell[0] * self.num_cols + cell[1]

    def state(self, cell: Cell, carrying: bool, levels: Sequence[int], docked: bool) -> int:
        """The state of a situation: the agent's cell, its item, every need's level, docked.

        Args:
            cell: The agent's cell.
            carrying: Whether it carries the item.
            levels: Every need's level, energy first (their bins are the state).
            docked: The step before started and ended on the station here (ignored
                off the stations).
        """
        return self.state_at(cell, carrying, self.level_index(levels), docked)

    def stride(self, docked: bool) -> int:
        """How far apart :meth:`state_at` puts two consecutive level indices of one situation."""
        return 2 if docked else 2 * self.num_cells

    def outcomes(self, index: int, kinds: StepKinds) -> tuple[LevelOutcome, ...]:
        """Where a level index goes in one step: every combination of the needs' outcomes.

        Args:
            index: The level index before the step.
            kinds: Of each need, energy first: ``(entered energy, restores, cost)``.

        Returns:
            The distinct outcomes, in increasing order of next index (-1: a need ran out).
        """
        per_need = [
            level_outcomes(b, bins, *kind)
            for b, bins, kind in zip(self.bins_of(index), self.levels, kinds, strict=True)
        ]
        if len(per_need) == 1:
            return per_need[0]
        combined: dict[tuple[int, bool], float] = {}
        for combination in product(*per_need):
            following = 0
            for (b, _, _), bins in zip(combination, self.levels, strict=True):
                following = -1 if b < 0 or following < 0 else following * bins.num_bins + b
            is_below = any(below for _, below, _ in combination)
            share = math.prod(p for _, _, p in combination)
            key = (following, is_below)
            combined[key] = combined.get(key, 0.0) + share
        return tuple((b, is_below, p) for (b, is_below), p in sorted(combined.items()))


def energy_bins(world: WorldConfig, config: JointConfig) -> LevelBins:
    """The energy's bins: ``bin_width`` units each, charged at ``charge_rate`` on C."""
    return LevelBins(
        world.max_energy,
        config.bin_width,
        config.num_bins,
        world.charge_rate,
        config.charge_reward_below,
    )


@cache
def joint_space(
    layout: Layout, world: WorldConfig | None = None, config: JointConfig | None = None
) -> JointSpace:
    """The joint table's states on a layout and world (their needs' stations must be in it).

    Raises:
        InputError: If the layout lacks a need's station.
    """
    world = world if world is not None else WorldConfig()
    config = config if config is not None else JointConfig()
    check_stations(layout, tuple(need.station for need in world.needs))
    share = config.charge_reward_below / world.max_energy
    levels = [energy_bins(world, config)]
    stations = [layout.terminal_c]
    rewards = [CHARGE_REWARD]
    for need in world.needs:
        width = max(1, -(-need.capacity // config.num_bins))
        threshold = share * need.capacity
        levels.append(
            LevelBins(need.capacity, width, config.num_bins, need.restore_rate, threshold)
        )
        station = layout.station(need.station)
        assert station is not None
        stations.append(station)
        rewards.append(need.reward)
    return JointSpace(
        layout.num_cols,
        layout.num_rows * layout.num_cols,
        tuple(levels),
        tuple(stations),
        tuple(rewards),
    )


def num_joint_states(
    layout: Layout, config: JointConfig, world: WorldConfig | None = None
) -> int:
    """Rows of the joint table: every (cell, carrying, level index), then the docked ones."""
    return joint_space(layout, world, config).num_states


def joint_state(
    cell: Cell, carrying: bool, energy: int, docked: bool, layout: Layout, config: JointConfig
) -> int:
    """The joint state of a situation in a world with energy alone (:meth:`JointSpace.state`).

    Args:
        cell: The agent's cell.
        carrying: Whether it carries the item.
        energy: Its energy (its bin is the state).
        docked: The step before started and ended on C (ignored off C).
        layout: The static layout.
        config: The bins.
    """
    return joint_space(layout, None, config).state(cell, carrying, (energy,), docked)


LevelOutcome = tuple[int, bool, float]
"""``(next bin or index, -1 for depletion; the stay started below the restoring threshold;
probability)``."""
StepKinds = tuple[tuple[int, bool, int], ...]
"""Of each need, energy first: ``(entered energy, restores, cost)`` of one step."""


@cache
def level_outcomes(
    level_bin: int, bins: LevelBins, delta: int, restores: bool, cost: int
) -> tuple[LevelOutcome, ...]:
    """Where one need's bin goes in one step, with its level uniform over the bin's values.

    The world's order (SPEC 1.5, 1.8): the entered cell's energy (Obj-, energy only),
    or what a step that starts and ends on the need's station restores, then the
    step's cost, clamped to ``0 .. capacity``; 0 is depletion.

    Args:
        level_bin: The bin before the step.
        bins: The need's bins, capacity and restore rate.
        delta: Energy of the entered cell (-10 for an Obj-, else 0; 0 for other needs).
        restores: The step starts and ends on the need's station.
        cost: What the step costs the need.

    Returns:
        The distinct outcomes, in increasing order of next bin.
    """
    width, last, capacity = bins.width, bins.num_bins - 1, bins.capacity
    low = max(1, level_bin * width)
    high = capacity if level_bin == last else level_bin * width + width - 1
    high = min(high, capacity)
    if low > high:  # a bin above the need's capacity: never entered
        return ()
    level = np.arange(low, high + 1)
    after = level + delta
    if restores:
        after = np.minimum(capacity, after + bins.restore_rate)
    after = np.clip(np.minimum(capacity, after) - cost, 0, capacity)
    next_bins = np.where(after <= 0, -1, np.minimum(last, after // width))
    below = level < bins.threshold
    outcomes: dict[tuple[int, bool], int] = {}
    for b, is_below in zip(next_bins.tolist(), below.tolist(), strict=True):
        key = (int(b), bool(is_below and restores))
        outcomes[key] = outcomes.get(key, 0) + 1
    count = len(level)
    return tuple((b, is_below, n / count) for (b, is_below), n in sorted(outcomes.items()))


def energy_outcomes(
    energy_bin: int,
    enter_delta: int,
    charges: bool,
    cost: int,
    world: WorldConfig,
    config: JointConfig,
) -> tuple[LevelOutcome, ...]:
    """Where an energy bin goes in one step (:func:`level_outcomes` of the battery).

    Args:
        energy_bin: The bin before the step.
        enter_delta: Energy of the entered cell (-10 for an Obj-, else 0).
        charges: The step starts and ends on C.
        cost: The move cost, or the idle cost for STAY.
        world: The battery and charge rate.
        config: The bins and the charge threshold.
    """
    return level_outcomes(energy_bin, energy_bins(world, config), enter_delta, charges, cost)


def joint_num_outcomes(layout: Layout, world: WorldConfig, config: JointConfig) -> int:
    """At most how many outcomes one (state, action) of the joint MDP has, without building it.

    Over every kind of step the layout's objects allow (entered energy, where the
    robot stays: C, a need's station or elsewhere, a move or STAY), the product of
    each need's most outcomes from one bin: the ``K`` of the joint MDP's tables, or
    more when a kind is never used.
    """
    space = joint_space(layout, world, config)
    present = [CELL_OBJECTS[int(kind)] for kind in np.unique(layout.cells)]
    deltas = {0} | {
        obj.energy_on_enter for obj in present if config.plus_energy or not obj.is_consumed_on_enter
    }
    # Where a step may restore: nowhere, or one need's station (C for the energy).
    restoring = [None, *range(len(space.levels))]
    best = 1
    for delta, where, moving in product(sorted(deltas), restoring, (True, False)):
        count = 1
        for index, bins in enumerate(space.levels):
            cost = _step_cost(world, index, moving)
            kind = (delta if index == 0 else 0, where == index, cost)
            count *= max(len(level_outcomes(b, bins, *kind)) for b in range(bins.num_bins))
        best = max(best, count)
    return best


def _step_cost(world: WorldConfig, index: int, moving: bool) -> int:
    """What a step costs need ``index`` (0: the energy, then ``world.needs``)."""
    if index == 0:
        return world.move_cost if moving else world.idle_cost
    need = world.needs[index - 1]
    return need.step_cost + (need.move_cost if moving else 0)


def joint_reward_bound(config: JointConfig, world: WorldConfig | None = None) -> float:
    """A bound on ``|reward|`` of one joint step: every reward of the module docstring at once."""
    entered = max(abs(obj.reward_on_enter) for obj in CELL_OBJECTS)
    needs = world.needs if world is not None else ()
    restoring = max((CHARGE_REWARD, *(abs(need.reward) for need in needs)))
    return (
        DELIVERY_REWARD + abs(BUMP_REWARD) + entered + restoring + abs(config.depletion_reward)
    )


JOINT_MAX_BYTES = 2 * 2**30
"""The most bytes making the joint table may take (2 GiB); a larger one is refused."""
JOINT_BUILD_BYTES_PER_ENTRY = 105
"""Peak bytes per (state, action, outcome) while the joint MDP is built (its tables and
their work arrays; measured as 104, 95 and 95 on fig2 and on open 60 x 60 and 100 x 100
layouts)."""


def joint_table_bytes(
    layout: Layout, world: WorldConfig | None = None, config: JointConfig | None = None
) -> int:
    """The bytes making the joint table takes at its peak: states x actions x outcomes x 105.

    Its MDP is built with :data:`JOINT_BUILD_BYTES_PER_ENTRY` bytes per (state, action,
    outcome), more than its tables and Q tables hold once it is built; counted from the
    layout, the world's needs and the bins, without building anything.

    Raises:
        InputError: If the layout lacks a need's station.
    """
    world = world if world is not None else WorldConfig()
    config = config if config is not None else JointConfig()
    num_states = num_joint_states(layout, config, world)
    num_actions = len(moves(world.connectivity)) * NUM_GRIPPER_ACTIONS
    entries = num_states * num_actions * joint_num_outcomes(layout, world, config)
    return entries * JOINT_BUILD_BYTES_PER_ENTRY


def joint_refusal(
    layout: Layout,
    world: WorldConfig | None = None,
    config: JointConfig | None = None,
    max_bytes: int = JOINT_MAX_BYTES,
) -> str | None:
    """Why the joint table of this layout and world is not made, in one line, or None.

    It is not made when :func:`joint_table_bytes` is above ``max_bytes``
    (:data:`JOINT_MAX_BYTES` by default); an experiment asks at plan time and sits the
    ``joint`` rule out of the case, with this reason.

    Raises:
        InputError: If the layout lacks a need's station.
    """
    world = world if world is not None else WorldConfig()
    config = config if config is not None else JointConfig()
    size = joint_table_bytes(layout, world, config)
    if size <= max_bytes:
        return None
    states = num_joint_states(layout, config, world)
    outcomes = joint_num_outcomes(layout, world, config)
    needs = len(world.need_names)
    return (
        f"the joint table of {layout.name} with {needs} need{'s' if needs != 1 else ''}"
        f" ({states:,} states x {len(moves(world.connectivity)) * NUM_GRIPPER_ACTIONS} actions"
        f" x {outcomes} outcomes) would take {size / 2**30:.1f} GiB to make, above its"
        f" {max_bytes / 2**30:g} GiB limit"
    )
