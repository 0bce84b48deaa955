"""The goals tree as data (SPEC 3.1): loading, checks with their position, and a goal
added through the TOML description alone taking part in the competition.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import gymnasium as gym
import pytest

from attentional import ENV_ID
from attentional.agent.attention import danger_of_moving
from attentional.agent.config import AgentConfig
from attentional.agent.tree import load_tree, parse_tree
from attentional.attentional_agent import AttentionalAgent
from attentional.errors import InputError
from attentional.sessions.session import run_session
from attentional.world.config import WorldConfig
from attentional.world.moving import MovingObject, patrol_path
from tests.agent.conftest import CROSSING, Driver, layout_of, value_maps_of

SHIPPED = resources.files("attentional.data").joinpath("goals.toml").read_text("utf-8")

SECOND_AVOID = """
[[goal]]
id = "avoid_mobj_2"
label = "Avoid MObj 2"
parent = "collision_avoidance"
behaviour = "avoid_mobj"
value_map = "avoid_mobj"
value = 10
"""


def _with_second_avoid_goal_first() -> str:
    """The shipped tree with ``avoid_mobj_2`` as Collision-Avoidance's first child."""
    marker = '[[goal]]\nid = "avoid_mobj"\n'
    assert SHIPPED.count(marker) == 1
    return SHIPPED.replace(marker, SECOND_AVOID.lstrip() + "\n" + marker)


def test_the_shipped_tree_is_the_papers_figure_1() -> None:
    tree = load_tree()
    parents = {goal.id: goal.parent for goal in tree.goal}
    kinds = {goal.id: goal.kind for goal in tree.goal}
    assert [g for g, p in parents.items() if p is None] == [
        "transport",
        "power_monitor",
        "collision_avoidance",
    ]
    assert [g for g, p in parents.items() if p == "transport"] == [
        "goto_A",
        "get_item",
        "goto_B",
        "leave_item",
    ]
    assert [g for g, p in parents.items() if p == "power_monitor"] == ["recharge", "collect_plus"]
    assert [g for g, p in parents.items() if p == "recharge"] == ["goto_C", "dock"]
    assert [g for g, p in parents.items() if p == "collision_avoidance"] == [
        "avoid_mobj",
        "avoid_sobj",
        "avoid_minus",
    ]
    assert kinds["transport"] == kinds["recharge"] == "sequence"
    assert kinds["power_monitor"] == kinds["collision_avoidance"] == "selector"
    assert tree.tie_order == ("collision_avoidance", "power_monitor", "transport")


def test_load_tree_reads_a_file(tmp_path: Path) -> None:
    path = tmp_path / "goals.toml"
    path.write_text(SHIPPED + SECOND_AVOID, encoding="utf-8")
    tree = load_tree(path)
    assert tree.goal[-1].id == "avoid_mobj_2"
    with pytest.raises(InputError, match="no such goals tree file"):
        load_tree(tmp_path / "missing.toml")


def _id_line(text: str, goal_id: str, occurrence: int = 1) -> int:
    """The 1-based line of the ``occurrence``-th ``id = "goal_id"`` in a tree's text."""
    lines = [i for i, line in enumerate(text.splitlines(), 1) if line == f'id = "{goal_id}"']
    return lines[occurrence - 1]


def _key_line(text: str, goal_id: str, key: str, occurrence: int = 1) -> int:
    """The line of ``key = ...`` in the ``occurrence``-th goal with this id (the id line itself
    for ``key == "id"``)."""
    start = _id_line(text, goal_id, occurrence)
    if key == "id":
        return start
    lines = text.splitlines()
    for number in range(start, len(lines) + 1):
        if lines[number - 1].startswith(f"{key} ="):
            return number
    raise AssertionError(f"no {key} after line {start}")


@pytest.mark.parametrize(
    ("old", "new", "message", "goal_id", "occurrence", "key"),
    [
        (
            'behaviour = "avoid_minus"',
            'behaviour = "avoid_plus"',
            "unknown behaviour",
            "avoid_minus",
            1,
            "behaviour",
        ),
        ('id = "dock"', 'id = "recharge"', "duplicate goal id 'recharge'", "recharge", 2, "id"),
        (
            'parent = "recharge"\nbehaviour = "dock"',
            'parent = "nowhere"\nbehaviour = "dock"',
            "parent 'nowhere' is not listed before it",
            "dock",
            1,
            "parent",
        ),
        ('when = ["at_C"]', 'when = ["docked"]', "unknown condition 'docked'", "dock", 1, "when"),
        (
            'when = ["at_C"]',
            'when = ["not at_c"]',
            r"unknown condition 'not at_c' \(did you mean at_C\? known: ",
            "dock",
            1,
            "when",
        ),
        (
            'behaviour = "avoid_minus"',
            'behaviour = "avoid_minsu"',
            r"unknown behaviour 'avoid_minsu' \(did you mean avoid_minus\? known: ",
            "avoid_minus",
            1,
            "behaviour",
        ),
        (
            'label = "Dock"',
            'labl = "Dock"',
            r"labl: unknown field \(did you mean goal\.8\.label\?\)",
            "dock",
            1,
            "labl",
        ),
        (
            'value_map = "goto_C"\n',
            "",
            "behaviour 'goto' needs a value_map",
            "goto_C",
            1,
            "behaviour",
        ),
        (
            'boundary_variable = "energy"',
            'boundary_variable = "water"',
            "unknown internal variable 'water' \\(known: energy\\)",
            "power_monitor",
            1,
            "boundary_variable",
        ),
    ],
    ids=[
        "behaviour",
        "duplicate",
        "parent",
        "condition",
        "condition guessed",
        "behaviour guessed",
        "field guessed",
        "map",
        "internal variable",
    ],
)
def test_a_bad_tree_is_one_error_at_its_goal(
    old: str, new: str, message: str, goal_id: str, occurrence: int, key: str
) -> None:
    assert SHIPPED.count(old) == 1
    text = SHIPPED.replace(old, new)
    with pytest.raises(InputError, match=message) as raised:
        parse_tree(text, "goals.toml")
    error = raised.value
    assert error.source == "goals.toml"
    assert error.line == _key_line(text, goal_id, key, occurrence)
    assert error.col == 1 + len(f"{key} = ")
    assert str(error).startswith(f"goals.toml:{error.line}:{error.col}: ")
    assert "\n" not in str(error)


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("nan", "must be a finite number"),
        ("inf", "must be a finite number"),
        ("-inf", "must be a finite number"),
        ("true", "valid number"),  # not 1.0
        ('"20"', "valid number"),  # not 20.0
        ("1e308", "less than or equal to 1000000"),
        ("-1000001", "greater than or equal to -1000000"),
        ("[20]", "valid number"),
    ],
)
def test_a_goal_value_is_a_finite_number_in_its_range(value: str, message: str) -> None:
    # Transport's value: a NaN there made every weight NaN, and Power Monitor never won.
    text = SHIPPED.replace("value = 20 ", f"value = {value} ", 1)
    assert text != SHIPPED
    with pytest.raises(InputError, match=message) as raised:
        parse_tree(text, "goals.toml")
    line = _key_line(text, "transport", "value")
    assert str(raised.value).startswith(f"goals.toml:{line}:9: goal.0.value: ")
    assert "\n" not in str(raised.value)


def test_the_bounds_of_a_goal_value_are_accepted() -> None:
    for value in ("1000000", "-1000000", "0.5", "20"):
        tree = parse_tree(SHIPPED.replace("value = 20 ", f"value = {value} ", 1))
        assert tree.goal[0].value == float(value)
    assert isinstance(parse_tree(SHIPPED).goal[0].value, float)  # an integer is a number


@pytest.mark.parametrize(
    ("line", "message"),
    [
        ("value_total = nan", "value_total: must be a finite number"),
        ("value_total = 0", "value_total: Input should be greater than 0"),
        ("value_total = 1e10", "value_total: Input should be less than or equal to 1000000000"),
        ('value_total = "52"', "value_total: Input should be a valid number"),
        (
            "value_total = 51.5",
            r"value_total: 51.5 is below the sum of \|value\| over the goals \(52\)",
        ),
    ],
)
def test_value_total_is_bounded_and_not_below_the_values(line: str, message: str) -> None:
    text = line + "\n" + SHIPPED
    with pytest.raises(InputError, match=f"^goals.toml:1:15: {message}"):
        parse_tree(text, "goals.toml")


def test_value_total_at_the_sum_of_the_values_is_the_default() -> None:
    assert parse_tree("value_total = 52\n" + SHIPPED).intrinsic_weights() == pytest.approx(
        parse_tree(SHIPPED).intrinsic_weights()
    )


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ('value_map = "goto_A"', 'value_map = "../goto_A"', r"goal\.1\.value_map: String should"),
        ('id = "dock"', f'id = "{"d" * 65}"', r"goal\.8\.id: String should have at most 64"),
        ('when = ["at_C"]', "when = [" + ", ".join(['"at_C"'] * 17) + "]", "at most 16"),
        ('label = "Dock"', "label = 3", r"goal\.8\.label: Input should be a valid string"),
        ('kind = "selector"\nvalue = 10', 'kind = "selector"\nvalue = false', "valid number"),
    ],
)
def test_names_and_lists_of_a_tree_are_bounded(old: str, new: str, message: str) -> None:
    assert SHIPPED.count(old) == 1
    with pytest.raises(InputError, match=message) as raised:
        parse_tree(SHIPPED.replace(old, new), "goals.toml")
    assert raised.value.line is not None and raised.value.col is not None


def test_a_tree_of_too_many_goals_is_refused() -> None:
    goals = "".join(f'[[goal]]\nid = "g{i}"\nbehaviour = "dock"\nvalue = 1\n' for i in range(1001))
    with pytest.raises(InputError, match="goal: Tuple should have at most 1000 items"):
        parse_tree(goals, "goals.toml")


def test_other_bad_trees() -> None:
    with pytest.raises(InputError, match="invalid TOML"):
        parse_tree("[[goal]\n")
    with pytest.raises(InputError, match=r"goal\.0\.wieght"):
        parse_tree('[[goal]]\nid = "g"\nbehaviour = "dock"\nwieght = 1\nvalue = 1\n')
    with pytest.raises(InputError, match="a leaf needs a behaviour"):
        parse_tree('[[goal]]\nid = "g"\nvalue = 1\n')
    with pytest.raises(InputError, match="a selector needs children"):
        parse_tree('[[goal]]\nid = "g"\nkind = "selector"\nvalue = 1\n')
    with pytest.raises(InputError, match="no goal has a non-zero value"):
        parse_tree('[[goal]]\nid = "g"\nbehaviour = "dock"\n')
    with pytest.raises(InputError, match="tie_order: 'dock' is not a top-level goal"):
        parse_tree(SHIPPED.replace('tie_order = ["collision_avoidance"', 'tie_order = ["dock"'))


def test_a_missing_map_is_an_input_error() -> None:
    layout = layout_of(CROSSING, "crossing")
    maps = dict(value_maps_of(layout))
    del maps["goto_C"]
    with pytest.raises(InputError, match="no value map 'goto_C' for goal 'Goto C'"):
        AttentionalAgent(layout, maps)
    tree = parse_tree(SHIPPED + SECOND_AVOID.replace('map = "avoid_mobj"', 'map = "avoid_mobj_2"'))
    with pytest.raises(InputError, match="no value map 'avoid_mobj_2'"):
        AttentionalAgent(layout, value_maps_of(layout), tree=tree)


def test_a_map_of_the_wrong_shape_is_an_input_error() -> None:
    layout = layout_of(CROSSING, "crossing")
    four = WorldConfig(connectivity=4)
    # 8-connected avoid maps (9 actions) for a 4-connected agent (5 actions).
    with pytest.raises(InputError, match=r"map 'goto_A' has shape \(\d+, 9\), but goal 'Goto A'"):
        AttentionalAgent(layout, value_maps_of(layout), world=four)
    maps = dict(value_maps_of(layout))
    maps["energy"] = maps["energy"][:600]
    with pytest.raises(InputError, match=r"map 'energy' has shape \(600, 1\).*\(1001, 1\)"):
        AttentionalAgent(layout, maps)
    maps = dict(value_maps_of(layout))
    maps["avoid_sobj"] = maps["avoid_minus"]
    with pytest.raises(InputError, match=r"map 'avoid_sobj' has shape \(26, 9\).*\(256, 9\)"):
        AttentionalAgent(layout, maps)
    # Avoid maps of R = 3 (5x5 offsets) for an agent of R = 4 (7x7).
    with pytest.raises(InputError, match=r"map 'avoid_mobj' has shape \(226, 9\).*\(442, 9\)"):
        AttentionalAgent(layout, value_maps_of(layout), config=AgentConfig(attention_range=4))


# --- a goal added through the TOML description alone -------------------------------------------


def test_a_second_avoid_goal_changes_every_weight() -> None:
    weights = parse_tree(SHIPPED + SECOND_AVOID).intrinsic_weights()
    assert weights["avoid_mobj_2"] == pytest.approx(10 / 62)
    assert weights["transport"] == pytest.approx(20 / 62)
    assert weights["power_monitor"] == pytest.approx(10 / 62)
    assert weights["collision_avoidance"] == pytest.approx(5 / 62)
    assert weights["avoid_minus"] == pytest.approx(1 / 62)
    assert weights["goto_B"] == pytest.approx(20 / 62)
    assert sum(
        weights[g]
        for g in (
            "transport",
            "power_monitor",
            "collect_plus",
            "collision_avoidance",
            "avoid_mobj",
            "avoid_sobj",
            "avoid_minus",
            "avoid_mobj_2",
        )
    ) == pytest.approx(1.0)


def test_a_second_avoid_goal_takes_part_in_the_competition_and_wins_the_motor() -> None:
    tree = parse_tree(_with_second_avoid_goal_first())
    layout = layout_of(CROSSING, "crossing")
    mobj = MovingObject(1, patrol_path((0, 7), (6, 7)), start=0)
    won, clean = [], []
    for seed in (1, 2, 3):
        driver = Driver(layout, moving=[mobj], tree=tree, seed=seed)
        driver.run(40)
        assert "avoid_mobj_2" in [goal.id for goal in driver.agent.goals]
        assert driver.agent.goal("transport").weight == pytest.approx(20 / 62)
        for step in driver.steps:
            assert step.indices["avoid_mobj_2"] == step.indices["avoid_mobj"]
            if step.motor_goal == "collision_avoidance":
                won.append(step.motor_leaf)
            k = max(
                (danger_of_moving(step.decision.intended, c) for c in step.predicted()),
                default=0.0,
            )
            _, sensory, motor, _ = step.indices["avoid_mobj_2"]
            if k and not sensory and motor == pytest.approx(k):
                clean.append(step)
                # Two alarmed children now: (5/62 + k + 2 (10/62 + k) / 4) / 6.
                leaf = (10 / 62 + k) / 4
                assert step.priority("avoid_mobj_2") == pytest.approx(leaf)
                assert step.priority("collision_avoidance") == pytest.approx(
                    (5 / 62 + k + 2 * leaf) / 6
                )
    assert clean
    assert won and set(won) == {"avoid_mobj_2"}  # the selector's first child of the best


def test_a_second_avoid_goal_is_in_the_trace() -> None:
    tree = parse_tree(SHIPPED + SECOND_AVOID)
    layout = layout_of(CROSSING, "crossing")
    world = WorldConfig(transport_commands=1)
    mobj = MovingObject(1, patrol_path((0, 7), (6, 7)), start=0)
    env = gym.make(ENV_ID, layout=layout, moving=[mobj], config=world)
    agent = AttentionalAgent(layout, value_maps_of(layout), tree=tree, world=world, seed=1)
    result = run_session(env, agent, seed=1)
    assert result.trace is not None
    trace = result.trace.arrays()
    ids = list(trace["goal_ids"])
    assert ids[-1] == "avoid_mobj_2"
    column = trace["priority"][:, ids.index("avoid_mobj_2")]
    assert column.max() > 10 / 62 / 4  # it was alarmed at some step
    assert result.summary["deliveries"] == 1


@pytest.mark.parametrize(
    ("text", "leaf"),
    [
        (SHIPPED + SECOND_AVOID, "avoid_mobj"),  # equal indices: the first-listed child
        (SHIPPED + SECOND_AVOID.replace("value = 10", "value = 20"), "avoid_mobj_2"),
    ],
    ids=["equal", "heavier"],
)
def test_collision_avoidance_descends_to_its_best_avoid_goal(text: str, leaf: str) -> None:
    tree = parse_tree(text)
    layout = layout_of(CROSSING, "crossing")
    mobj = MovingObject(1, patrol_path((0, 7), (6, 7)), start=0)
    driver = Driver(layout, moving=[mobj], tree=tree, seed=1)
    driver.run(40)
    won = [step for step in driver.steps if step.motor_goal == "collision_avoidance"]
    assert won
    assert {step.motor_leaf for step in won} == {leaf}
    for step in won:
        assert step.priority(leaf) == max(
            step.priority("avoid_mobj"), step.priority("avoid_mobj_2")
        )


def test_a_selector_s_child_can_be_left_out_the_other_weights_unchanged() -> None:
    tree = load_tree()
    less = tree.without("avoid_mobj")
    assert [g.id for g in less.goal] == [g.id for g in tree.goal if g.id != "avoid_mobj"]
    kept = less.intrinsic_weights()
    assert kept == {g: w for g, w in tree.intrinsic_weights().items() if g != "avoid_mobj"}
    assert kept["avoid_sobj"] == 5 / 52
    without_sobj = less.without("avoid_sobj")  # Collision-Avoidance keeps Avoid Obj-
    with pytest.raises(ValueError, match="'avoid_minus' is the only child of the selector"):
        without_sobj.without("avoid_minus")
    with pytest.raises(ValueError, match="'dock' is a step of the sequence 'recharge'"):
        tree.without("dock")
    with pytest.raises(ValueError, match=r"'nobody' is not a goal of the tree \(top-level"):
        tree.without("nobody")
