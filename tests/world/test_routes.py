"""Route changes of moving objects (SPEC 1.4 v2): how an object continues, worked out by hand.

The layout of these tests, 5 rows x 9 columns (row 0 on top):

    A........
    .........
    .........
    .........
    B.......C

A patrol along row 2 from (2, 1) to (2, 5) walks (2, 1) (2, 2) (2, 3) (2, 4) (2, 5)
(2, 4) (2, 3) (2, 2) and again; ``cells[k]`` below is its cell after k steps.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from attentional.errors import InputError
from attentional.world.config import WorldConfig
from attentional.world.dynamics import World
from attentional.world.env import GridWorldEnv
from attentional.world.grid import Cell
from attentional.world.layout import Layout, load_layout
from attentional.world.moving import (
    MAX_PATROL_LENGTH,
    MIN_PATROL_LENGTH,
    MovingObject,
    RouteChange,
    loop_path,
    path_fault,
    patrol_path,
)
from attentional.world.routes import (
    CHANGE_STEPS,
    RouteChangeError,
    cell_at,
    draw_route_changes,
    entry_index,
    is_on_line,
    is_on_perimeter,
    route_fault,
    with_route_changes,
)
from tests.conftest import layout_of

WIDE = """\
A........
.........
.........
.........
B.......C
"""


@pytest.fixture
def wide() -> Layout:
    return layout_of(WIDE, "wide")


def walk(layout: Layout, obj: MovingObject, steps: int) -> list[Cell]:
    """The object's cell after 0, 1, ..., ``steps`` steps of a World (the agent stays at A)."""
    world = World(layout, [obj], WorldConfig(), np.random.default_rng(0))
    cells = [world.mobj_cells[0]]
    for _ in range(steps):
        world.step(0, 0)
        cells.append(world.mobj_cells[0])
    return cells


def patrol(start: Cell, end: Cell, changes: Sequence[tuple[int, Cell, Cell]] = ()) -> MovingObject:
    obj = MovingObject(0, patrol_path(start, end), kind="patrol")
    return with_route_changes(obj, [(at, patrol_path(a, b)) for at, a, b in changes])


def test_a_patrol_whose_end_moves_out_passes_its_old_turning_point(wide: Layout) -> None:
    # After 4 steps it is at its old end (2, 5), coming from (2, 4): it goes straight on.
    obj = patrol((2, 1), (2, 5), [(4, (2, 1), (2, 7))])
    assert walk(wide, obj, 9) == [
        (2, 1), (2, 2), (2, 3), (2, 4), (2, 5), (2, 6), (2, 7), (2, 6), (2, 5), (2, 4),
    ]  # fmt: skip
    assert walk(wide, patrol((2, 1), (2, 5)), 5)[5] == (2, 4)  # where it turned before


def test_a_patrol_whose_end_moves_in_turns_at_its_new_end(wide: Layout) -> None:
    # After 2 steps it is at (2, 3), heading east; (2, 3) is the new end: it turns there.
    obj = patrol((2, 1), (2, 5), [(2, (2, 1), (2, 3))])
    assert walk(wide, obj, 6) == [(2, 1), (2, 2), (2, 3), (2, 2), (2, 1), (2, 2), (2, 3)]


def test_a_patrol_keeps_its_heading_inside_the_new_segment(wide: Layout) -> None:
    # After 6 steps it is at (2, 3) heading west; the new segment reaches (2, 0), so it
    # passes (2, 1), where it used to turn, and turns at (2, 0).
    obj = patrol((2, 1), (2, 5), [(6, (2, 0), (2, 4))])
    assert walk(wide, obj, 10)[6:] == [(2, 3), (2, 2), (2, 1), (2, 0), (2, 1)]
    assert walk(wide, patrol((2, 1), (2, 5)), 9)[6:] == [(2, 3), (2, 2), (2, 1), (2, 2)]


def test_the_order_of_the_new_ends_does_not_matter(wide: Layout) -> None:
    forward = patrol((2, 1), (2, 5), [(4, (2, 1), (2, 7))])
    backward = patrol((2, 1), (2, 5), [(4, (2, 7), (2, 1))])
    assert walk(wide, forward, 20) == walk(wide, backward, 20)


def test_two_changes_one_after_the_other(wide: Layout) -> None:
    # At 4 the end moves out to (2, 7); at 6 the object is at (2, 7) and the ends become
    # (2, 3)-(2, 8): (2, 7) is inside now, so it goes on to (2, 8) and turns there.
    obj = patrol((2, 1), (2, 5), [(4, (2, 1), (2, 7)), (6, (2, 3), (2, 8))])
    assert walk(wide, obj, 12)[6:] == [(2, 7), (2, 8), (2, 7), (2, 6), (2, 5), (2, 4), (2, 3)]
    assert [cell_at(obj, k) for k in range(13)] == walk(wide, obj, 12)


def test_a_change_at_step_0_applies_from_the_first_step(wide: Layout) -> None:
    # At reset the object is at (2, 1), having come from (2, 2) (the cycle's last cell):
    # heading west, and (2, 1) is now inside (2, 0)-(2, 3), so it goes on to (2, 0).
    obj = patrol((2, 1), (2, 5), [(0, (2, 0), (2, 3))])
    assert walk(wide, obj, 4) == [(2, 1), (2, 0), (2, 1), (2, 2), (2, 3)]


def test_a_loop_whose_corner_moves_in_turns_where_it_went_straight(wide: Layout) -> None:
    # Clockwise (1, 2)-(3, 6): (1, 2) (1, 3) (1, 4) (1, 5) (1, 6) (2, 6) (3, 6) (3, 5) (3, 4)
    # (3, 3) (3, 2) (2, 2). At 2 it is at (1, 4); the new corners (1, 4) and (3, 6) are on
    # its perimeter, so it now turns north at (3, 4) instead of going on to (3, 3).
    obj = with_route_changes(
        MovingObject(0, loop_path((1, 2), (3, 6)), kind="loop"),
        [(2, loop_path((1, 4), (3, 6)))],
    )
    assert walk(wide, obj, 10)[2:] == [
        (1, 4), (1, 5), (1, 6), (2, 6), (3, 6), (3, 5), (3, 4), (2, 4), (1, 4),
    ]  # fmt: skip


def test_a_counter_clockwise_loop_keeps_its_direction(wide: Layout) -> None:
    # Counter-clockwise from (1, 2): (2, 2) after 1 step. The new rectangle (2, 2)-(3, 6)
    # is walked counter-clockwise too: down to (3, 2), east along row 3, up to (2, 6), and
    # west along row 2 where it used to go on up to (1, 6).
    obj = with_route_changes(
        MovingObject(0, loop_path((1, 2), (3, 6), clockwise=False), kind="loop"),
        [(1, loop_path((2, 2), (3, 6), clockwise=False))],
    )
    assert walk(wide, obj, 8)[1:] == [
        (2, 2), (3, 2), (3, 3), (3, 4), (3, 5), (3, 6), (2, 6), (2, 5),
    ]  # fmt: skip


def test_entry_index_goes_straight_on_where_it_can() -> None:
    old = patrol_path((2, 1), (2, 5))
    new = patrol_path((2, 0), (2, 8))  # (2, 4) occurs twice: eastward at 4, westward at 12
    assert entry_index(old, 3, new) == 4  # came from (2, 3): east
    assert entry_index(old, 5, new) == 12  # came from (2, 5): west
    with pytest.raises(ValueError, match=r"\[2, 4\], which is not on the new route"):
        entry_index(old, 3, patrol_path((2, 5), (2, 8)))


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ([(-1, ((2, 1), (2, 2)))], "at = -1"),
        ([(2, patrol_path((2, 1), (2, 3))), (2, patrol_path((2, 1), (2, 4)))], "increasing"),
        ([(3, patrol_path((2, 6), (2, 8)))], r"at step 3 the object is at \[2, 4\]"),
    ],
)
def test_bad_changes_are_refused(
    changes: list[tuple[int, tuple[Cell, ...]]], message: str
) -> None:
    with pytest.raises(RouteChangeError, match=message):
        with_route_changes(MovingObject(0, patrol_path((2, 1), (2, 5))), changes)


def test_erratic_objects_take_no_route_change() -> None:
    erratic = MovingObject(0, patrol_path((2, 1), (2, 5)), erratic=True)
    with pytest.raises(RouteChangeError, match="non-erratic objects only"):
        with_route_changes(erratic, [(3, patrol_path((2, 1), (2, 4)))])


def test_lines_and_perimeters() -> None:
    assert is_on_line((0, 1), (3, 4), (5, 6))  # the diagonal, beyond its end
    assert is_on_line((0, 1), (3, 4), (-1, 0))
    assert not is_on_line((0, 1), (3, 4), (0, 2))
    assert is_on_line((2, 1), (2, 5), (2, 8)) and not is_on_line((2, 1), (2, 5), (3, 3))
    assert is_on_perimeter((1, 2), (3, 6), (1, 4)) and is_on_perimeter((1, 2), (3, 6), (2, 6))
    assert not is_on_perimeter((1, 2), (3, 6), (2, 4))  # inside
    assert not is_on_perimeter((1, 2), (3, 6), (1, 7))  # on the top line, beyond the corner


def test_the_env_checks_the_changes_of_objects_made_in_code(wide: Layout) -> None:
    good = patrol((2, 1), (2, 5), [(4, (2, 1), (2, 7))])
    assert route_fault(wide, good) is None
    into_c = MovingObject(
        0, patrol_path((4, 2), (4, 5)), changes=(RouteChange(0, patrol_path((4, 2), (4, 8)), 0),)
    )
    assert route_fault(wide, into_c) == "route change 0: path cell [4, 8] enters terminal C"
    wrong_entry = MovingObject(0, good.path, changes=(RouteChange(4, good.changes[0].path, 0),))
    assert route_fault(wide, wrong_entry) == (
        "route change 0: entry 0 is not where the object continues (4)"
    )
    with pytest.raises(InputError, match="moving object 0: route change 0: path cell"):
        GridWorldEnv(layout=wide, moving=[into_c])


# --- Generated route changes -----------------------------------------------------------


@pytest.fixture(scope="module")
def fig2() -> Layout:
    return load_layout("fig2")


def mobj_cells(env: GridWorldEnv, seed: int, steps: int) -> list[list[Cell]]:
    env.reset(seed=seed)
    world = env.world
    assert world is not None
    cells = [list(world.mobj_cells)]
    for _ in range(steps):
        world.step(0, 0)
        cells.append(list(world.mobj_cells))
    return cells


def test_without_route_changes_the_world_is_drawn_as_before(fig2: Layout) -> None:
    plain = GridWorldEnv(layout=fig2, config={"erratic_fraction": 0.5})
    zero = GridWorldEnv(layout=fig2, config={"erratic_fraction": 0.5}, route_changes=0)
    plain.reset(seed=3)
    zero.reset(seed=3)
    assert plain.moving_objects == zero.moving_objects
    assert all(not obj.changes for obj in zero.moving_objects)
    assert mobj_cells(plain, 3, 300) == mobj_cells(zero, 3, 300)


def test_route_changes_leave_the_objects_and_the_pauses_as_they_were(fig2: Layout) -> None:
    config = {"erratic_fraction": 0.5, "p_pause": 0.3}
    plain = GridWorldEnv(layout=fig2, config=config)
    changed = GridWorldEnv(layout=fig2, config=config, route_changes=2)
    plain.reset(seed=5)
    changed.reset(seed=5)
    assert [(o.id, o.path, o.start, o.erratic) for o in plain.moving_objects] == [
        (o.id, o.path, o.start, o.erratic) for o in changed.moving_objects
    ]
    assert any(obj.changes for obj in changed.moving_objects)
    first = min(c.at for obj in changed.moving_objects for c in obj.changes)
    before, after = mobj_cells(plain, 5, 900), mobj_cells(changed, 5, 900)
    assert before[: first + 1] == after[: first + 1]
    assert before != after
    for i, obj in enumerate(changed.moving_objects):
        if obj.erratic:  # no changes, and the same pauses
            assert [row[i] for row in before] == [row[i] for row in after]


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 4))
def test_generated_changes_follow_the_rules(seed: int, count: int) -> None:
    layout = load_layout("fig2")
    env = GridWorldEnv(layout=layout, route_changes=count)
    env.reset(seed=seed)
    low, high = CHANGE_STEPS
    for obj in env.moving_objects:
        if obj.erratic or obj.kind not in ("patrol", "loop"):
            assert obj.changes == ()
            continue
        assert len(obj.changes) <= count
        steps = [change.at for change in obj.changes]
        assert steps == sorted(set(steps)) and all(low <= at <= high for at in steps)
        assert route_fault(layout, obj) is None
        start, end = obj.path[0], obj.path[len(obj.path) // 2]
        top_left = obj.path[0]
        bottom_right = (max(r for r, _ in obj.path), max(c for _, c in obj.path))
        for change in obj.changes:
            assert path_fault(layout, change.path) is None
            assert change.path[change.entry] == cell_at(obj, change.at)
            if obj.kind == "patrol":
                assert all(is_on_line(start, end, cell) for cell in change.path)
                assert MIN_PATROL_LENGTH <= len(change.path) // 2 <= MAX_PATROL_LENGTH
            else:
                assert all(
                    top_left[0] <= r <= bottom_right[0] and top_left[1] <= c <= bottom_right[1]
                    for r, c in change.path
                )
        world = World(layout, [obj], WorldConfig(), np.random.default_rng(0))
        for step in range(high + 5):
            assert world.mobj_cells[0] == cell_at(obj, step)
            world.step(0, 0)


def test_route_changes_keep_the_generators_patrol_lengths(fig2: Layout) -> None:
    # A patrol of one move flips between two cells, turning at every step; the generator
    # never draws one (2 to 11 moves), and neither may a route change. Before this rule,
    # seeds 2, 4, 5 and 6 of fig2 each had one (seed 24's made a forward model that never
    # learns walk the robot into it 415 steps running).
    lengths = []
    for seed in range(10):
        env = GridWorldEnv(layout=fig2, route_changes=2)
        env.reset(seed=seed)
        for obj in env.moving_objects:
            if obj.kind == "patrol":
                lengths += [len(obj.path) // 2] + [len(c.path) // 2 for c in obj.changes]
    assert len(lengths) > 40
    assert min(lengths) == MIN_PATROL_LENGTH == 2
    assert max(lengths) <= MAX_PATROL_LENGTH


def test_a_patrol_walled_in_at_both_ends_keeps_its_route(wide: Layout) -> None:
    # (2, 1)-(2, 3) with walls beyond both ends: its only segment of 2 moves or more is itself.
    rows = WIDE.splitlines()
    rows[2] = "#...#...."
    walled = layout_of("\n".join(rows) + "\n", "walled")
    obj = MovingObject(0, patrol_path((2, 1), (2, 3)), kind="patrol")
    assert draw_route_changes(obj, walled, 2, np.random.default_rng(0)).changes == ()


def test_draw_route_changes_leaves_erratic_objects_and_the_generator_alone(
    fig2: Layout,
) -> None:
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    erratic = MovingObject(0, patrol_path((3, 3), (3, 6)), erratic=True, kind="patrol")
    assert draw_route_changes(erratic, fig2, 3, rng) is erratic
    assert draw_route_changes(MovingObject(1, ((3, 3),)), fig2, 3, rng).changes == ()
    assert rng.bit_generator.state == state
