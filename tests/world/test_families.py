"""World families (SPEC 1.6.1): each family's rules recomputed from its layouts, over seeds."""

from __future__ import annotations

import itertools
import math
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from attentional.errors import InputError
from attentional.world.config import WorldConfig
from attentional.world.dynamics import World
from attentional.world.env import GridWorldEnv
from attentional.world.families import FAMILIES, Family, family, family_overrides, toml_value
from attentional.world.grid import Cell, Gripper, moves
from attentional.world.layout import (
    Layout,
    check_layout,
    check_stations,
    generated_layout,
    load_layout,
    parse_layout,
)
from attentional.world.objects import CellKind
from attentional.world.shortest import distances_from, shortest_length

SEEDS = st.integers(0, 2**63 - 1)
EXAMPLES = settings(max_examples=12, deadline=None)
STATIONS = {"C": CellKind.TERMINAL_C, "W": CellKind.STATION_W, "F": CellKind.STATION_F}
STATIONS["H"] = CellKind.STATION_H


def check_member(name: str, seed: int) -> Layout:
    """What every family promises: a valid layout, its name, same bytes, read back by name."""
    layout = family(name).layout(seed)
    assert layout.name == layout.source == f"generated:{name}:{seed}"
    assert layout.shape == (30, 50)
    check_layout(layout)
    assert parse_layout(layout.to_text(), "<file>", name=layout.name) == layout
    assert family(name).layout(seed).cells.tobytes() == layout.cells.tobytes()
    assert load_layout(layout.name) == layout
    return layout


def stations_of(layout: Layout) -> dict[str, Cell]:
    """Every station of the layout by symbol, C included."""
    found = {symbol: layout.cells_of(kind) for symbol, kind in STATIONS.items()}
    assert all(len(cells) <= 1 for cells in found.values())
    return {symbol: cells[0] for symbol, cells in found.items() if cells}


@pytest.mark.parametrize("count", [1, 2, 3, 4])
@EXAMPLES
@given(seed=SEEDS)
def test_a_needs_family_spreads_its_stations_off_the_corridor(count: int, seed: int) -> None:
    layout = check_member(f"needs-{count}", seed)
    world = family(f"needs-{count}").world()
    stations = stations_of(layout)
    assert list(stations) == ["C", "W", "F", "H"][:count]
    check_stations(layout, tuple(need.station for need in world.needs))
    a, b = layout.terminal_a, layout.terminal_b
    for cell in stations.values():
        for connectivity in (8, 4):
            direct = shortest_length(layout, a, b, connectivity)
            by_station = shortest_length(layout, a, cell, connectivity) + shortest_length(
                layout, cell, b, connectivity
            )
            assert by_station >= direct + 10  # off the A-B corridor
    for one, other in itertools.combinations(stations.values(), 2):
        assert shortest_length(layout, one, other) >= 10  # away from one another
    # From any cell with a full level, a need reaches its station and back on half of it.
    for cell, capacity, per_move in zip(
        stations.values(),
        world.capacities,
        [world.move_cost, *(need.step_cost + need.move_cost for need in world.needs)],
        strict=True,
    ):
        farthest = int(distances_from(layout, cell, 8, avoid_minus=True).max())
        assert 2 * farthest * per_move <= capacity


@pytest.mark.parametrize("count", [2, 3, 4])
def test_the_station_nearest_b_is_not_the_same_need_on_every_seed(count: int) -> None:
    nearest = set()
    for seed in range(20):
        layout = family(f"needs-{count}").layout(seed)
        stations = stations_of(layout)
        lengths = {s: shortest_length(layout, layout.terminal_b, c) for s, c in stations.items()}
        nearest.add(min(lengths, key=lambda symbol: lengths[symbol]))
    assert len(nearest) >= 2


def test_the_needs_drain_in_different_ways() -> None:
    world = family("needs-4").world()
    assert world.need_names == ("energy", "water", "food", "health")
    assert world.capacities == (1000, 300, 700, 500)
    steps_to_empty_moving = [
        world.max_energy // world.move_cost,
        *(need.capacity // (need.step_cost + need.move_cost) for need in world.needs),
    ]
    assert steps_to_empty_moving == [1000, 300, 350, 500]
    assert [need.step_cost for need in world.needs] == [1, 1, 0]  # waiting drains two of them


@EXAMPLES
@given(seed=SEEDS)
def test_traffic_layouts_are_valid(seed: int) -> None:
    check_member("traffic", seed)


def test_traffic_has_60_to_120_moving_objects_on_seeds_0_to_49() -> None:
    traffic = family("traffic")
    world = traffic.world()
    counts, erratic, changing = [], 0, 0
    for seed in range(50):
        env = GridWorldEnv(
            layout=traffic.layout(seed),
            config=world,
            route_changes=traffic.overrides["experiment.route_changes"],
        )
        env.reset(seed=seed)
        objects = env.moving_objects
        counts.append(len(objects))
        erratic += sum(obj.erratic for obj in objects)
        # A step where an object has no other route leaves it as it is (SPEC 1.4 v2).
        assert all(len(obj.changes) <= (0 if obj.erratic else 3) for obj in objects)
        changing += sum(len(obj.changes) == 3 for obj in objects)
    assert min(counts) >= 60 and max(counts) <= 120
    assert max(counts) - min(counts) >= 20  # drawn from the range, not one count
    assert 0.25 <= erratic / sum(counts) <= 0.35  # 0.3 of them
    assert changing >= 0.9 * (sum(counts) - erratic)  # the others change route 3 times


def route_cells(layout: Layout) -> list[Cell]:
    """Every cell of a shortest A-B path (8-connected, past static objects only)."""
    a, b = layout.terminal_a, layout.terminal_b
    from_a, from_b = distances_from(layout, a), distances_from(layout, b)
    length = from_a[b]
    on_route = (from_a >= 0) & (from_b >= 0) & (from_a + from_b == length)
    return [(int(r), int(c)) for r, c in np.argwhere(on_route)]


def safe_moves_to_c(layout: Layout, to_c: np.ndarray, cell: Cell) -> int:
    """Moves from ``cell`` to C past SObj and Obj- (a robot on an Obj- steps off it first).

    ``to_c``: the safe moves from C to every cell (the moves are the same both ways).
    """
    if to_c[cell] >= 0:
        return int(to_c[cell])
    row, col = cell
    around = [
        int(to_c[r, c])
        for r in range(row - 1, row + 2)
        for c in range(col - 1, col + 2)
        if layout.in_bounds((r, c)) and (r, c) != cell and to_c[r, c] >= 0
    ]
    return 1 + min(around) if around else -1


@EXAMPLES
@given(seed=SEEDS)
def test_far_station_keeps_c_off_the_route_the_battery_short_and_every_leg_in_margin(
    seed: int,
) -> None:
    layout = check_member("far-station", seed)
    energy = family("far-station").world().max_energy
    assert energy == 90
    a, b, c = layout.terminals
    a_to_b = shortest_length(layout, a, b)
    by_c = shortest_length(layout, a, c) + shortest_length(layout, c, b)
    assert by_c >= a_to_b + 10  # C off the route
    assert energy <= 0.95 * (a_to_b + by_c)  # no cycle A->B->C->A on one battery
    from_c = distances_from(layout, c, 8, avoid_minus=True)
    to_c = [safe_moves_to_c(layout, from_c, cell) for cell in route_cells(layout)]
    assert min(to_c) >= 0 and 2 * max(to_c) <= 0.7 * energy  # C -> route -> C in margin
    detours = [
        shortest_length(layout, a, plus) + shortest_length(layout, plus, b) - a_to_b
        for plus in layout.plus_cells
    ]
    assert len(detours) == 4
    assert sorted(detours)[:2] == [0, 0] and min(sorted(detours)[2:]) >= 6  # on and off it


def test_far_station_robot_reaches_c_from_the_route_s_worst_cell_on_a_full_battery() -> None:
    layout = family("far-station").layout(0)
    config = family("far-station").world()
    to_c = distances_from(layout, layout.terminal_c, 8, avoid_minus=True)
    worst = max(route_cells(layout), key=lambda cell: safe_moves_to_c(layout, to_c, cell))
    world = World(layout, (), config, np.random.default_rng(0))
    world.agent = worst
    steps = 0
    while world.agent != layout.terminal_c:
        row, col = world.agent
        options = [
            (int(to_c[row + d_row, col + d_col]), (d_row, d_col))
            for d_row, d_col in moves(8)[1:]
            if layout.in_bounds((row + d_row, col + d_col)) and to_c[row + d_row, col + d_col] >= 0
        ]
        _, step = min(options)
        events = world.step(moves(8).index(step), Gripper.NONE)
        assert not events.depleted
        steps += 1
    assert steps == safe_moves_to_c(layout, to_c, worst) < config.max_energy
    assert world.energy >= config.max_energy - steps > 0  # an Obj+ on the way adds to it


def test_families_draw_their_own_layouts_from_a_seed() -> None:
    texts = {name: family(name).layout(5).to_text() for name in FAMILIES}
    texts["generated"] = generated_layout(5).to_text()
    assert len(set(texts.values())) == len(texts)
    assert len({family("traffic").layout(seed).to_text() for seed in range(5)}) == 5


def test_a_family_s_overrides_are_a_config_s_fields_and_set_strings() -> None:
    from attentional.sessions.config import load_config

    for name, member in FAMILIES.items():
        config = load_config(None, family_overrides(name))
        for key, value in member.overrides.items():
            section, field = key.split(".")
            given_value = getattr(getattr(config, section), field)
            if field == "needs":
                given_value = tuple(need.model_dump() for need in given_value)
            assert given_value == value, (name, key)
        assert config.world == member.world()
    assert family_overrides("far-station") == ["world.max_energy=90", "world.connectivity=8"]
    water = family_overrides("needs-2")[-1]
    assert water == (
        'world.needs=[{name = "water", station = "W", capacity = 300, step_cost = 1,'
        " move_cost = 0, restore_rate = 100, reward = 10.0}]"
    )


def test_a_family_s_overrides_are_a_sweep_case_s_fields() -> None:
    from attentional.engine.grid import sweep_of_cases

    cases = [(name, dict(member.overrides)) for name, member in FAMILIES.items()]
    sweep = sweep_of_cases({"experiment": {"simulations": 1}}, cases)
    configs = {point.values[0][1]: point.config for point in sweep.points}
    assert configs["traffic"].experiment.route_changes == 3
    assert configs["traffic"].world.moving_count_max == 120
    assert [need.name for need in configs["needs-3"].world.needs] == ["water", "food"]
    assert configs["far-station"].world.max_energy == 90


def test_toml_values_by_hand() -> None:
    assert toml_value(True) == "true" and toml_value(3) == "3" and toml_value(0.25) == "0.25"
    assert toml_value('say "hi"') == '"say \\"hi\\""'
    assert toml_value((1, [2.0], ())) == "[1, [2.0], []]"
    assert toml_value({"a": 1, "b c": "x"}) == '{a = 1, "b c" = "x"}'
    with pytest.raises(ValueError, match="not a finite number"):
        toml_value(math.inf)
    with pytest.raises(ValueError, match="not a TOML value"):
        toml_value(None)


@pytest.mark.parametrize(
    ("name", "overrides", "message"),
    [
        ("Far_Station", {}, "lower-case words"),
        ("seed", {}, "not 'seed'"),
        ("-x", {}, "lower-case words"),
        ("ok", {"world": 1}, "'world' is not section.field"),
        ("ok", {"world.max_energy": None}, "NoneType None is not a TOML value"),
    ],
)
def test_a_family_is_refused_for_a_bad_name_or_override(
    name: str, overrides: dict[str, object], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        Family(name, "", generated_layout, overrides)


def test_an_unknown_family_is_named_with_the_closest_one() -> None:
    with pytest.raises(InputError) as caught:
        family("trafic")
    assert str(caught.value) == (
        "family: unknown family 'trafic' (did you mean traffic? families: needs-1, needs-2,"
        " needs-3, needs-4, traffic, far-station)"
    )


@pytest.mark.parametrize(
    ("ref", "message"),
    [
        ("generated:nope:1", "generated:nope:1: unknown family 'nope' (families: needs-1,"),
        ("generated:farstation:1", "did you mean far-station?"),
        ("generated:traffic", "generated:traffic: a generated layout is named generated:SEED,"),
        ("generated:traffic:", "generated:FAMILY:SEED"),
        ("generated:traffic:-1", "generated:FAMILY:SEED"),
        ("generated:Traffic:1", "generated:FAMILY:SEED"),
        ("generated:traffic:1:30x50", "generated:FAMILY:SEED"),
        (f"generated:traffic:{2**63}", f"the seed must be 0 to {2**63 - 1}, not {2**63}"),
    ],
)
def test_bad_family_names_are_one_line(ref: str, message: str) -> None:
    with pytest.raises(InputError) as caught:
        load_layout(ref)
    assert message in str(caught.value)
    assert "\n" not in str(caught.value)


def test_a_family_s_seed_is_read_as_a_number() -> None:
    assert load_layout("generated:traffic:007") == family("traffic").layout(7)


def test_a_fresh_interpreter_knows_the_shipped_families() -> None:
    code = "from attentional.world.layout import load_layout\n"
    code += "print(load_layout('generated:needs-3:2').name)"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert run.stdout == "generated:needs-3:2\n"


def test_the_world_settings_of_a_family_are_checked_when_it_is_made() -> None:
    with pytest.raises(ValueError, match=r"family broken: world\.max_energy: Input should be"):
        Family("broken", "", generated_layout, {"world.max_energy": 0})
    with pytest.raises(ValueError, match="family busy: world: Value error, moving_count_min"):
        Family("busy", "", generated_layout, {"world.moving_count_min": 30})
    with pytest.raises(ValueError, match=r"family wet: world\.needs\.0\.station: Input should be"):
        Family("wet", "", generated_layout, {"world.needs": ({"name": "w", "station": "C"},)})
    assert Family("plain", "", generated_layout, {}).world() == WorldConfig()


def test_safe_moves_step_off_an_obj_minus_by_hand() -> None:
    from attentional.world.family_layouts import moves_to
    from attentional.world.objects import SYMBOL_TO_KIND

    rows = (".....", ".-#.C", ".....")
    cells = np.array([[SYMBOL_TO_KIND[s] for s in row] for row in rows], dtype=np.int8)
    # Around the wall at (1, 2) and the Obj- at (1, 1); on the Obj-, one step to (0, 2)
    # or (2, 2), two moves from C.
    assert moves_to(cells, (1, 4)).tolist() == [
        [4, 3, 2, 1, 1],
        [4, 3, -1, 1, 0],
        [4, 3, 2, 1, 1],
    ]


def test_the_command_line_says_a_bad_family_name_in_one_line(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from attentional.cli import main

    assert main(["world", "check", "generated:far-station:2", "generated:nope:1"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "generated:far-station:2: ok\n"
    assert captured.err.startswith("generated:nope:1: unknown family 'nope' (families: needs-1,")
    assert captured.err.count("\n") == 1
    assert main(["world", "show", "--layout", "generated:traffic:x"]) == 2
    assert capsys.readouterr().err == (
        "generated:traffic:x: a generated layout is named generated:SEED,"
        " generated:SEED:ROWSxCOLS or generated:FAMILY:SEED\n"
    )
