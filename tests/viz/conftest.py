"""A hand-made session trace in the format of version 2, small enough to check by eye.

The 10 x 8 layout (row 0 on top)::

    ........
    .A....B.
    ........
    ..##....
    ..##..-.
    ........
    .+......
    ........
    ......C.
    ........

The robot picks the item at A (1, 1) at step 0, walks east and delivers it at B
(1, 6) at step 6, walks back west and is hit by moving object 7 at step 9
(the object steps into the cell the robot aims at), then Power Monitor wins the
motor at step 14 (a switch) and the robot walks to C (8, 6), where it docks
from step 23 on. Moving object 7 walks to and fro on row 2, object 9 up and
down column 7; the agent sees object 7 only (object 9's prediction is -1).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from attentional.viz import plots, session_plots, trajectory
from attentional.world.grid import moves
from attentional.world.layout import Layout

LAYOUT_TEXT = (
    "........",
    ".A....B.",
    "........",
    "..##....",
    "..##..-.",
    "........",
    ".+......",
    "........",
    "......C.",
    "........",
)
_KIND = {".": 0, "#": 1, "+": 2, "-": 3, "A": 4, "B": 5, "C": 6}

GOALS = (
    # id, name, parent index
    ("transport", "Transport", -1),
    ("goto_A", "Goto A", 0),
    ("get_item", "Get Item", 0),
    ("goto_B", "Goto B", 0),
    ("leave_item", "Leave Item", 0),
    ("power_monitor", "Power Monitor", -1),
    ("recharge", "Recharge", 5),
    ("goto_C", "Goto C", 6),
    ("dock", "Dock", 6),
    ("collision_avoidance", "Collision-Avoidance", -1),
    ("avoid_mobj", "Avoid MObj", 9),
)
GOAL_INDEX = {goal_id: index for index, (goal_id, _, _) in enumerate(GOALS)}


def make_layout() -> Layout:
    """The 10 x 8 layout above."""
    return Layout("hand10x8", np.array([[_KIND[c] for c in line] for line in LAYOUT_TEXT]))

DELIVERY_STEP = 6
COLLISION_STEP = 9
SWITCH_STEP = 14
DOCK_STEP = 23
STEPS = 30
START_ENERGY = 600

# Motor actions in king-move order: 0 STAY, 1 N, 2 NE, 3 E, 4 SE, 5 S, 6 SW, 7 W, 8 NW.
MOTOR = (
    (0,)  # 0: pick at A
    + (3,) * 5  # 1-5: east to (1, 6)
    + (0,)  # 6: drop at B
    + (7, 7)  # 7-8: west to (1, 4)
    + (5,)  # 9: south into (2, 4), where object 7 arrives: a collision, the robot stays
    + (7, 7, 7, 7)  # 10-13: west to (1, 0)
    + (5, 5, 5, 4, 4, 4, 4, 3, 3)  # 14-22: south to (4, 0), south-east to (8, 4), east to C
    + (0,) * 7  # 23-29: docked at C (8, 6)
)
assert len(MOTOR) == STEPS


def _goal_values(steps: int) -> dict[str, np.ndarray]:
    """Hand-picked indices: Transport 0.096 idle, Power Monitor rising past it at the switch."""
    t = np.arange(steps, dtype=np.float64)
    shape = (steps, len(GOALS))
    sensory = np.zeros(shape)
    motor = np.zeros(shape)
    boundary = np.zeros(shape)
    boundary[:, GOAL_INDEX["power_monitor"]] = np.clip(0.02 * t, 0.0, 1.0)
    motor[COLLISION_STEP - 1 : COLLISION_STEP + 1, GOAL_INDEX["avoid_mobj"]] = 0.6
    motor[COLLISION_STEP - 1 : COLLISION_STEP + 1, GOAL_INDEX["collision_avoidance"]] = 0.6
    sensory[COLLISION_STEP, GOAL_INDEX["avoid_mobj"]] = 0.5
    priority = np.full(shape, 0.024)
    priority[:, : GOAL_INDEX["power_monitor"]] = 0.096
    # Power Monitor: 0.03 + 0.005 t, above Transport's 0.096 from step 14 on.
    priority[:, GOAL_INDEX["power_monitor"] : GOAL_INDEX["collision_avoidance"]] = (
        0.03 + 0.005 * t
    )[:, None]
    priority[COLLISION_STEP - 1, GOAL_INDEX["collision_avoidance"] :] = 0.2
    return {
        "priority": priority,
        "sensory_attention": sensory,
        "motor_attention": motor,
        "boundary_attention": boundary,
    }


def _mobj_cells(steps: int) -> np.ndarray:
    """Object 7 to and fro on row 2 between columns 0 and 7; object 9 on column 7, rows 3-8."""
    cells = np.zeros((steps, 2, 2), dtype=np.int64)
    row2 = [*range(0, 8), *range(6, 0, -1)]  # period 14
    col7 = [*range(3, 9), *range(7, 3, -1)]  # period 10
    for t in range(steps):
        # Object 7 reaches (2, 4) at step 10, the cell the robot aims at in step 9.
        cells[t, 0] = (2, row2[(t + 8) % len(row2)])
        cells[t, 1] = (col7[t % len(col7)], 7)
    return cells


def make_trace(detailed: bool = True) -> dict[str, np.ndarray]:
    """The session above as the arrays of a version-2 trace.

    ``detailed=False``: a light trace, without the goals' indices and the moving objects.
    """
    steps = STEPS
    king = moves(8)
    position = np.zeros((steps, 2), dtype=np.int64)
    intended = np.zeros((steps, 2), dtype=np.int64)
    cell = (1, 1)
    for t, motor_action in enumerate(MOTOR):
        position[t] = cell
        d_row, d_col = king[motor_action]
        intended[t] = (cell[0] + d_row, cell[1] + d_col)
        if t != COLLISION_STEP:
            cell = (cell[0] + d_row, cell[1] + d_col)
    gripper = np.zeros(steps, dtype=np.int64)
    gripper[0] = 1  # PICK
    gripper[DELIVERY_STEP] = 2  # DROP
    zeros = np.zeros(steps, dtype=np.int64)
    events = {
        key: zeros.copy()
        for key in (
            "collisions_mobj",
            "collisions_sobj",
            "picked",
            "delivered",
            "touched_plus",
            "touched_minus",
            "charged",
            "recharge",
        )
    }
    events["picked"][0] = 1
    events["delivered"][DELIVERY_STEP] = 1
    events["collisions_mobj"][COLLISION_STEP] = 1
    events["recharge"][DOCK_STEP] = 1
    events["moved"] = np.array(
        [int(t + 1 < steps and tuple(position[t + 1]) != tuple(position[t])) for t in range(steps)],
        dtype=np.int64,
    )
    energy = np.zeros(steps, dtype=np.int64)
    level = START_ENERGY
    for t in range(steps):
        energy[t] = level
        if t >= DOCK_STEP:
            events["charged"][t] = 50
        level += events["charged"][t] - 1 - 10 * events["collisions_mobj"][t]

    motor_goal = np.full(steps, GOAL_INDEX["transport"], dtype=np.int64)
    motor_goal[COLLISION_STEP - 1] = GOAL_INDEX["collision_avoidance"]
    motor_goal[SWITCH_STEP:] = GOAL_INDEX["power_monitor"]
    motor_leaf = np.full(steps, GOAL_INDEX["goto_B"], dtype=np.int64)
    motor_leaf[0] = GOAL_INDEX["get_item"]
    motor_leaf[DELIVERY_STEP] = GOAL_INDEX["leave_item"]
    motor_leaf[DELIVERY_STEP + 1 :] = GOAL_INDEX["goto_A"]
    motor_leaf[COLLISION_STEP - 1] = GOAL_INDEX["avoid_mobj"]
    motor_leaf[SWITCH_STEP:] = GOAL_INDEX["goto_C"]
    motor_leaf[DOCK_STEP:] = GOAL_INDEX["dock"]
    gripper_goal = np.full(steps, -1, dtype=np.int64)
    gripper_leaf = np.full(steps, -1, dtype=np.int64)
    gripper_goal[[0, DELIVERY_STEP]] = GOAL_INDEX["transport"]
    gripper_leaf[0] = GOAL_INDEX["get_item"]
    gripper_leaf[DELIVERY_STEP] = GOAL_INDEX["leave_item"]
    carrying = np.zeros(steps, dtype=np.bool_)
    carrying[1 : DELIVERY_STEP + 1] = True
    switched = np.zeros(steps, dtype=np.bool_)
    switched[SWITCH_STEP] = True
    suspended = np.zeros(steps, dtype=np.bool_)
    suspended[SWITCH_STEP:] = True

    mobj_cells = _mobj_cells(steps)
    predicted = np.full_like(mobj_cells, -1)
    predicted[:-1, 0] = mobj_cells[1:, 0]  # object 7 seen and predicted right
    predicted[-1, 0] = mobj_cells[-1, 0]

    trace: dict[str, np.ndarray] = {
        "format": np.array(2, dtype=np.int64),
        "rule": np.array("paper", dtype=np.str_),
        "layout_name": np.array("hand10x8", dtype=np.str_),
        "layout_cells": np.array(
            [[_KIND[ch] for ch in line] for line in LAYOUT_TEXT], dtype=np.int8
        ),
        "goal_ids": np.array([g[0] for g in GOALS], dtype=np.str_),
        "goal_names": np.array([g[1] for g in GOALS], dtype=np.str_),
        "goal_parents": np.array([g[2] for g in GOALS], dtype=np.int64),
        "motor_goal": motor_goal,
        "motor_leaf": motor_leaf,
        "gripper_goal": gripper_goal,
        "gripper_leaf": gripper_leaf,
        "energy": energy,
        "carrying": carrying,
        "switched": switched,
        "suspended": suspended,
        **events,
        "action": np.stack([np.array(MOTOR, dtype=np.int64), gripper], axis=1),
        "position": position,
        "intended": intended,
        "mobj_ids": np.array([7, 9], dtype=np.int64),
        "mobj_cells": mobj_cells,
        "mobj_predicted": predicted,
    }
    if detailed:
        trace.update(_goal_values(steps))
    else:
        for key in ("mobj_ids", "mobj_cells", "mobj_predicted"):
            del trace[key]
    return trace


NEEDS = (("water", "W", 50, 1), ("food", "F", 80, 2))
"""The needs beside energy of :func:`make_need_trace`: name, station, capacity, cost a step."""
STATIONS = {"W": (9, 0), "F": (0, 7)}
"""Where the stations are: corners the robot and the moving objects never reach."""
MAX_ENERGY = 1000


def make_need_trace(detailed: bool = True) -> dict[str, np.ndarray]:
    """The session above in a world with water and food (SPEC 1.8) beside energy.

    The layout gains the stations W (9, 0) and F (0, 7); water falls by 1 a step
    from 50, food by 2 from 80, both full at step 0 (levels before the action).
    """
    trace = make_trace(detailed)
    cells = trace["layout_cells"].copy()
    for symbol, cell in STATIONS.items():
        cells[cell] = 7 if symbol == "W" else 8  # CellKind.STATION_W, STATION_F
    t = np.arange(STEPS, dtype=np.int64)
    trace.update(
        layout_cells=cells,
        max_energy=np.array(MAX_ENERGY, dtype=np.int64),
        need_names=np.array([name for name, *_ in NEEDS], dtype=np.str_),
        need_stations=np.array([station for _, station, *_ in NEEDS], dtype=np.str_),
        need_capacities=np.array([capacity for *_, capacity, _ in NEEDS], dtype=np.int64),
        need_levels=np.stack([capacity - cost * t for *_, capacity, cost in NEEDS], axis=1),
    )
    return trace


@pytest.fixture
def trace() -> dict[str, np.ndarray]:
    """The hand-made session (fresh arrays for each test)."""
    return make_trace()


def assert_inside(figure: Any) -> None:
    """Every title, label, tick label and legend of ``figure`` lies whole inside its bounds.

    A clipped picture (a title cut at the top, a legend's last row at the bottom)
    has a text or a legend whose drawn extent crosses the figure's edge.
    """
    from matplotlib.legend import Legend
    from matplotlib.text import Text

    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    bounds = figure.bbox
    drawn = [
        artist
        for artist in figure.findobj(lambda a: isinstance(a, Text | Legend))
        if artist.get_visible() and (not isinstance(artist, Text) or artist.get_text())
    ]
    assert drawn
    for artist in drawn:
        box = artist.get_window_extent(renderer)
        inside = (
            box.x0 >= bounds.x0 - 1
            and box.y0 >= bounds.y0 - 1
            and box.x1 <= bounds.x1 + 1
            and box.y1 <= bounds.y1 + 1
        )
        assert inside, f"{artist} at {box} crosses the figure's {bounds}"
    tight = figure.get_tightbbox(renderer)
    whole = figure.bbox_inches
    assert tight.x0 >= whole.x0 and tight.y0 >= whole.y0, (tight, whole)
    assert tight.x1 <= whole.x1 + 0.01 and tight.y1 <= whole.y1 + 0.01, (tight, whole)


def read_png(path: Any) -> np.ndarray:
    """A PNG read back as ``(height, width, channels)`` floats of 0 to 1."""
    import matplotlib.image

    return np.asarray(matplotlib.image.imread(path))


def assert_white_border(image: np.ndarray) -> None:
    """Nothing drawn touches the image's edge: its outermost pixels are all white."""
    edges = np.concatenate([image[0], image[-1], image[:, 0], image[:, -1]])
    assert np.all(edges[:, :3] == 1.0), "something is drawn across the picture's edge"


@pytest.fixture
def figures(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    """The figures the plots would save, kept open to be read."""
    kept: list[Any] = []
    for module in (plots, session_plots, trajectory):
        monkeypatch.setattr(module, "save", lambda figure, path: kept.append(figure))
    yield kept
    import matplotlib.pyplot as plt

    for figure in kept:
        plt.close(figure)
