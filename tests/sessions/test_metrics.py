"""The measures of SPEC 4.1 and 4.2 on hand-built traces, against numbers counted by hand."""

from __future__ import annotations

import warnings
from collections.abc import Iterable

import numpy as np
import pytest

from attentional.sessions.metrics import (
    Cycle,
    PowerEpisode,
    bootstrap_interval,
    bootstrap_pooled_ratio,
    cycles_of,
    dodging_steps,
    handovers,
    homeostatic_deviation,
    mean_recharge_cycle_length,
    mean_recharge_cycle_steps,
    pooled_ratio,
    power_episodes,
    shortest_totals,
    stays,
    steps_per_delivery,
    switching_measures,
    terminal_legs,
)
from attentional.world.layout import Layout
from attentional.world.objects import CellKind
from tests.conftest import layout_of


def trace_of(
    steps: int,
    picked: Iterable[int] = (),
    delivered: Iterable[int] = (),
    charged: Iterable[int] = (),
    still: Iterable[int] = (),
    switched: Iterable[int] = (),
) -> dict[str, np.ndarray]:
    """A trace of ``steps`` steps with the given events; every step moves except ``still``."""

    def flags(at: Iterable[int], value: int = 1) -> np.ndarray:
        out = np.zeros(steps, dtype=np.int64)
        out[list(at)] = value
        return out

    moved = np.ones(steps, dtype=np.int64)
    moved[list(still)] = 0
    return {
        "picked": flags(picked),
        "delivered": flags(delivered),
        "charged": flags(charged, 100),
        "moved": moved,
        "switched": flags(switched).astype(bool),
    }


def test_homeostatic_deviation_by_hand() -> None:
    # Energy of 10 and water of 4, after each of 4 steps: shortfalls 0.1 0.2 0.3 0.4 and
    # 0.25 0.5 0.75 1. Per step (0.01 + 0.0625) / 2 = 0.03625, (0.04 + 0.25) / 2 = 0.145,
    # (0.09 + 0.5625) / 2 = 0.32625, (0.16 + 1) / 2 = 0.58; their mean 1.0875 / 4.
    levels = np.array([[9, 3], [8, 2], [7, 1], [6, 0]])
    assert homeostatic_deviation(levels, (10, 4)) == pytest.approx(0.271875, abs=1e-15)
    # One need: energy alone, 9 8 7 of 10: (0.01 + 0.04 + 0.09) / 3.
    assert homeostatic_deviation(levels[:3, :1], (10,)) == pytest.approx(0.14 / 3, abs=1e-15)


def test_homeostatic_deviation_is_0_full_1_empty_and_weighs_a_low_need_more() -> None:
    assert homeostatic_deviation(np.array([[10, 4], [10, 4]]), (10, 4)) == 0.0
    assert homeostatic_deviation(np.array([[0, 0]]), (10, 4)) == 1.0
    assert homeostatic_deviation(np.zeros((0, 2)), (10, 4)) == 0.0
    # The same total shortfall (half a capacity), all on one need or shared: squared, one
    # need run low counts twice as much.
    one_low = homeostatic_deviation(np.array([[5, 4]]), (10, 4))
    both_down = homeostatic_deviation(np.array([[7.5, 3]]), (10, 4))
    assert one_low == pytest.approx(0.125) and both_down == pytest.approx(0.0625)


# A (0, 0), B (2, 4), C (4, 0); a wall down column 2 from row 0 to row 2.
WALL_MAP = """\
A.#..
..#..
..#.B
.....
C....
"""


def test_a_cycle_runs_from_pick_to_pick_and_the_last_is_dropped() -> None:
    # Two steps before the first PICK, three PICKs, a tail after the last one.
    trace = trace_of(30, picked=[2, 10, 21], delivered=[6, 15])
    cycles = cycles_of(trace)
    assert [(c.start, c.end) for c in cycles] == [(2, 10), (10, 21)]
    assert [c.length for c in cycles] == [8, 11]
    assert not any(c.has_recharge for c in cycles)
    assert [c.waypoints for c in cycles] == [("A", "B", "A"), ("A", "B", "A")]


def test_no_cycle_before_a_second_pick() -> None:
    assert cycles_of(trace_of(12)) == []
    assert cycles_of(trace_of(12, picked=[3], delivered=[8])) == []


def test_length_counts_only_the_steps_that_moved() -> None:
    # Steps 0..9 of the cycle: 2 bumps or waits and 4 docked steps on C do not move.
    trace = trace_of(12, picked=[0, 10], delivered=[3], charged=[5, 6, 7, 8], still=[1, 2])
    trace["moved"][[5, 6, 7, 8]] = 0
    (cycle,) = cycles_of(trace)
    assert cycle.length == 10 - 2 - 4
    assert cycle.has_recharge


def test_a_charge_outside_every_cycle_is_no_recharge_cycle() -> None:
    # Charging before the first PICK and after the last one belongs to no complete cycle.
    trace = trace_of(20, picked=[4, 12], delivered=[8], charged=[1, 2, 15])
    (cycle,) = cycles_of(trace)
    assert not cycle.has_recharge
    assert mean_recharge_cycle_length([cycle]) is None


def test_waypoint_order_follows_the_first_delivery_and_the_first_charge() -> None:
    abca = trace_of(20, picked=[0, 19], delivered=[5], charged=[9, 10, 11])
    acba = trace_of(20, picked=[0, 19], delivered=[12], charged=[4, 5])
    assert cycles_of(abca)[0].waypoints == ("A", "B", "C", "A")
    assert cycles_of(acba)[0].waypoints == ("A", "C", "B", "A")


def test_mean_recharge_cycle_length_averages_recharge_cycles_only() -> None:
    cycles = [
        Cycle(0, 10, 10, True, ("A", "B", "C", "A")),
        Cycle(10, 14, 4, False, ("A", "B", "A")),
        Cycle(14, 30, 15, True, ("A", "C", "B", "A")),
    ]
    assert mean_recharge_cycle_length(cycles) == pytest.approx(12.5)
    assert mean_recharge_cycle_length(cycles[1:2]) is None
    assert mean_recharge_cycle_length([]) is None


def test_a_cycle_s_steps_count_every_step_its_length_only_the_moves() -> None:
    # Steps 0..9: the PICK at 0, a bump at 3 and two docked steps at 6, 7 stay in place.
    trace = trace_of(12, picked=[0, 10], delivered=[4], charged=[6, 7], still=[0, 3, 6, 7])
    (cycle,) = cycles_of(trace)
    assert (cycle.length, cycle.steps) == (10 - 4, 10)


def _recharge_session(waits: int) -> dict[str, np.ndarray]:
    """One recharge cycle of 20 steps and ``waits`` more in place; then the next PICK.

    PICK at 0, DROP at 8, docked at 12 and 13: four steps that stay, so 16 moves.
    The waits come after step 4 (the robot stays where it is, then goes on).
    """
    still = [0, 8, 12, 13]
    shifted = [at + waits if at > 4 else at for at in still]
    return trace_of(
        20 + waits + 1,
        picked=[0, 20 + waits],
        delivered=[8 + waits],
        charged=[12 + waits, 13 + waits],
        still=[*shifted, *range(5, 5 + waits)],
    )


def test_waiting_in_a_recharge_cycle_lowers_the_ratio_in_steps_only() -> None:
    best, waiting = cycles_of(_recharge_session(0)), cycles_of(_recharge_session(3))
    assert [(c.length, c.steps, c.has_recharge) for c in best] == [(16, 20, True)]
    assert [(c.length, c.steps, c.has_recharge) for c in waiting] == [(16, 23, True)]
    in_moves, in_steps = (
        pooled_ratio(np.array([mean(best)]), np.array([mean(waiting)]))
        for mean in (mean_recharge_cycle_length, mean_recharge_cycle_steps)
    )
    assert in_moves == 1.0  # the waits are not moves: the paper's ratio cannot see them
    assert in_steps == pytest.approx(20 / 23)  # 0.870


def test_mean_recharge_cycle_steps_averages_recharge_cycles_only() -> None:
    cycles = [
        Cycle(0, 12, 10, True, ("A", "B", "C", "A")),
        Cycle(12, 16, 4, False, ("A", "B", "A")),
        Cycle(16, 35, 15, True, ("A", "C", "B", "A")),
    ]
    assert mean_recharge_cycle_steps(cycles) == pytest.approx((12 + 19) / 2)
    assert mean_recharge_cycle_steps(cycles[1:2]) is None
    assert mean_recharge_cycle_steps([]) is None


def test_steps_per_delivery() -> None:
    assert steps_per_delivery(1012, 10) == pytest.approx(101.2)
    assert steps_per_delivery(5000, 0) is None


def test_shortest_totals_sum_the_bfs_tours_of_recharge_cycles() -> None:
    layout = layout_of(WALL_MAP, "wall")
    assert (layout.terminal_a, layout.terminal_b, layout.terminal_c) == ((0, 0), (2, 4), (4, 0))
    # King moves: A -> B must pass under the wall at (3, 2):
    #   (0,0) (1,1) (2,1) (3,2) (2,3) (2,4) = 5; B -> C = 4 ((3,3) (4,2) (4,1) (4,0)); C -> A = 4.
    # Rook moves: A -> B = 3 down + 4 right + 1 up = 8; B -> C = 2 + 4 = 6; C -> A = 4.
    cycles = [
        Cycle(0, 40, 30, True, ("A", "B", "C", "A")),
        Cycle(40, 50, 9, False, ("A", "B", "A")),  # not a recharge cycle: left out
        Cycle(50, 80, 20, True, ("A", "C", "B", "A")),
    ]
    assert shortest_totals(cycles, layout) == (13 + 13, 30 + 20)
    assert shortest_totals(cycles, layout, connectivity=4) == (18 + 18, 30 + 20)
    assert shortest_totals(cycles[1:2], layout) == (0, 0)


def test_the_terminal_legs_are_kept_by_contents_not_by_name() -> None:
    # The legs are worked out once per layout; an edited layout of the same name gets its own.
    walled = layout_of(WALL_MAP, "wall")
    opened = layout_of(WALL_MAP.replace("..#.B", "....B"), "wall")
    assert terminal_legs(walled)[("A", "B")] == 5
    assert terminal_legs(opened)[("A", "B")] == 4  # (0,0) (1,1) (2,2) (2,3) (2,4)
    assert terminal_legs(walled, 4)[("A", "B")] == 8
    assert terminal_legs(walled) is terminal_legs(walled)
    assert terminal_legs(walled)[("C", "A")] == terminal_legs(walled)[("A", "C")] == 4
    cycle = [Cycle(0, 40, 30, True, ("A", "B", "C", "A"))]
    assert shortest_totals(cycle, walled) == (13, 30)
    assert shortest_totals(cycle, opened) == (12, 30)
    cells = walled.cells.copy()
    cells[3:, 2] = CellKind.SOBJ  # the wall now runs to the bottom: no layout file could say so
    shut = Layout("shut", cells)
    with pytest.raises(ValueError, match="no path through A->B->C->A on shut"):
        shortest_totals(cycle, shut)


TRANSPORT, POWER, AVOID = 0, 1, 2
GOAL_LETTERS = {"T": TRANSPORT, "P": POWER, "A": AVOID}


def motor_trace(
    motor: str,
    switched: Iterable[int] = (),
    charged: Iterable[int] = (),
    plus: Iterable[int] = (),
    energy: Iterable[int] | None = None,
) -> dict[str, np.ndarray]:
    """A trace whose motor winner per step is spelled by ``motor`` (T, P, A)."""
    steps = len(motor)
    trace = trace_of(steps, charged=charged, switched=switched)
    touched = np.zeros(steps, dtype=np.int64)
    touched[list(plus)] = 1
    trace["touched_plus"] = touched
    trace["motor_goal"] = np.array([GOAL_LETTERS[c] for c in motor], dtype=np.int64)
    trace["energy"] = np.array(list(energy) if energy is not None else [500] * steps)
    return trace


def test_an_episode_that_charges_and_hands_back_succeeds() -> None:
    trace = motor_trace("TTPPPPTT", switched=[2], charged=[4])
    (episode,) = power_episodes(trace, TRANSPORT, session_succeeded=True)
    assert episode == PowerEpisode(2, 6, True, 500, counted=True, succeeded=True)


def test_an_episode_without_energy_gained_before_transport_is_back_fails() -> None:
    trace = motor_trace("TTPPPPTTTT", switched=[2], charged=[7])  # the charge comes too late
    (episode,) = power_episodes(trace, TRANSPORT, session_succeeded=True)
    assert episode.counted and not episode.succeeded and episode.end == 6


def test_an_obj_plus_is_energy_gained() -> None:
    trace = motor_trace("TPPT", switched=[1], plus=[2])
    assert power_episodes(trace, TRANSPORT, session_succeeded=True)[0].succeeded


def test_steps_held_by_collision_avoidance_do_not_close_an_episode() -> None:
    trace = motor_trace("TPAAPPTT", switched=[1], charged=[5])
    (episode,) = power_episodes(trace, TRANSPORT, session_succeeded=True)
    assert (episode.end, episode.succeeded) == (6, True)


def test_an_episode_open_when_the_last_delivery_ends_the_session_is_not_counted() -> None:
    trace = motor_trace("TTPPP", switched=[2], charged=[4])
    (episode,) = power_episodes(trace, TRANSPORT, session_succeeded=True)
    assert not episode.counted and not episode.succeeded
    measures = switching_measures(trace, TRANSPORT, POWER, "success", full_energy=900)
    assert measures["power_episodes"] == 0 and measures["episodes_uncounted"] == 1
    assert measures["switch_success"] is False  # no counted episode: never a success


@pytest.mark.parametrize("outcome", ["depleted", "truncated"])
def test_an_episode_open_at_depletion_or_truncation_fails(outcome: str) -> None:
    trace = motor_trace("TTPPP", switched=[2], charged=[4])
    (episode,) = power_episodes(trace, TRANSPORT, session_succeeded=False)
    assert episode.counted and not episode.succeeded
    measures = switching_measures(trace, TRANSPORT, POWER, outcome, full_energy=900)
    assert measures["power_episodes"] == 1 and measures["episodes_succeeded"] == 0
    assert measures["switch_success"] is False


def test_a_depleted_session_never_switches_successfully() -> None:
    trace = motor_trace("TPPTT", switched=[1], charged=[2])
    measures = switching_measures(trace, TRANSPORT, POWER, "depleted", full_energy=900)
    assert measures["episodes_succeeded"] == 1 and measures["switch_success"] is False


def test_episodes_full_counts_those_handed_back_at_nine_tenths_or_more() -> None:
    # With commitment off Transport takes the motor back after one charge (energy 680).
    energy = [590, 585, 580, 680, 680, 670, 665, 660, 1000, 999]
    trace = motor_trace("TPPTTPPPTT", switched=[1, 5], charged=[2, 7], energy=energy)
    measures = switching_measures(trace, TRANSPORT, POWER, "success", full_energy=900)
    assert measures["power_episodes"] == 2 and measures["episodes_succeeded"] == 2
    assert measures["episodes_full"] == 1  # 680 at the first close, 1000 at the second
    assert measures["switch_success"] is True


def test_handovers_count_passes_between_transport_and_power_either_way() -> None:
    assert handovers(motor_trace("TTPPTT"), TRANSPORT, POWER) == 2
    assert handovers(motor_trace("TAPAAT"), TRANSPORT, POWER) == 2  # avoid steps skipped
    assert handovers(motor_trace("TTAATT"), TRANSPORT, POWER) == 0
    assert handovers(motor_trace("TPTPTP"), TRANSPORT, POWER) == 5


def test_dodging_steps_are_the_steps_an_avoid_goal_holds_the_motor() -> None:
    assert dodging_steps(motor_trace("TTAAPAT"), [AVOID]) == 3
    assert dodging_steps(motor_trace("TTAAPAT"), [AVOID, POWER]) == 4  # two avoid goals
    assert dodging_steps(motor_trace("TTPPT"), [AVOID]) == 0
    assert dodging_steps(motor_trace("TTAAT"), []) == 0  # a tree without avoid goals


MOVE, WAIT = 3, 0
"""A motor action that moves (E) and STAY."""


def test_a_stay_with_a_move_open_is_a_wait_and_one_boxed_in_is_not() -> None:
    # Step:        0     1     2     3     4     5     6     7
    motor = [WAIT, MOVE, WAIT, WAIT, WAIT, WAIT, WAIT, MOVE]
    opened = [5, 3, 2, 0, 0, -1, 4, 0]
    # 0: the PICK at A; 4: docked on C; 6: the DROP at B: the task's work, no wait.
    # 2: stayed with 2 moves open; 3: stayed boxed in; 5: open moves not known; 7: moved.
    trace = trace_of(8, picked=[0], charged=[4], delivered=[6], still=[0, 2, 3, 4, 5, 6])
    trace["action"] = np.array([[m, 0] for m in motor], dtype=np.int64)
    trace["open_moves"] = np.array(opened, dtype=np.int64)
    assert stays(trace) == (1, 1)
    trace["open_moves"][3] = 1  # a move open at 3 too
    assert stays(trace) == (2, 0)
    trace["action"][3, 0] = MOVE  # it took it: no stay
    assert stays(trace) == (1, 0)


def test_the_pooled_ratio_is_a_ratio_of_means_not_a_mean_of_ratios() -> None:
    best, current = np.array([100.0, 100.0]), np.array([100.0, 300.0])
    assert pooled_ratio(best, current) == pytest.approx(200 / 400)
    assert np.mean(best / current) == pytest.approx((1 + 1 / 3) / 2)  # 0.667, not 0.5


def test_the_pooled_ratio_interval_resamples_simulations() -> None:
    best, current = np.array([110.0, 120, 100, 130, 90]), np.array([120.0, 150, 100, 170, 95])
    low, high = bootstrap_pooled_ratio(best, current, np.random.default_rng(0), resamples=2_000)
    assert low <= pooled_ratio(best, current) <= high
    assert min(best / current) <= low < high <= max(best / current)


def test_a_pooled_ratio_over_no_deliveries_has_no_interval_and_no_warning() -> None:
    # Steps per delivery of sessions that delivered nothing: every resample divides by 0.
    steps, deliveries = np.array([5000.0, 5000.0]), np.zeros(2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        low, high = bootstrap_pooled_ratio(steps, deliveries, np.random.default_rng(0), 200)
    assert np.isnan(low) and np.isnan(high)


def test_bootstrap_interval_contains_the_mean_and_is_seeded() -> None:
    values = np.array([0.62, 0.71, 0.55, 0.9, 0.83, 0.68, 0.77])

    def interval(seed: int) -> tuple[float, float]:
        return bootstrap_interval(values, np.random.default_rng(seed), resamples=2_000)

    low, high = interval(3)
    assert low <= values.mean() <= high
    assert values.min() <= low < high <= values.max()
    assert interval(3) == (low, high)
    assert interval(4) != (low, high)


def test_bootstrap_interval_of_constant_and_empty_values() -> None:
    rng = np.random.default_rng(0)
    assert bootstrap_interval(np.ones(5), rng, resamples=500) == (1.0, 1.0)
    low, high = bootstrap_interval(np.array([]), rng)
    assert np.isnan(low) and np.isnan(high)


def test_a_resample_without_deliveries_leaves_the_others_their_interval() -> None:
    # Two of five sessions delivered: some resamples draw only the other three and have
    # no ratio; they are left out, and the interval is that of the resamples with one.
    steps = np.array([900.0, 950.0, 1000.0, 1000.0, 1000.0])
    deliveries = np.array([10.0, 10.0, 0.0, 0.0, 0.0])
    low, high = bootstrap_pooled_ratio(steps, deliveries, np.random.default_rng(0), 10_000)
    assert 90.0 <= low <= pooled_ratio(steps, deliveries) <= high  # 242.5 steps per delivery
    # at most: one draw of a session that delivered (950 steps), four of 1000 that did not
    assert high <= (950.0 + 4 * 1000.0) / 10.0
