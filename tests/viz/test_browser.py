"""The replay page in a real browser: Debian's Chromium, driven headless by Playwright.

One browser for the module and one page per test, on the hand-made trace of
conftest.py. Skipped, with the reason, only where Chromium or Playwright is
missing.
"""

from __future__ import annotations

import io
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from attentional.viz.palette import AGENT_RGB, TOP_GOAL_RGB
from attentional.viz.replay import write_replay_html
from tests.browser import launch
from tests.viz.conftest import (
    COLLISION_STEP,
    DELIVERY_STEP,
    DOCK_STEP,
    STEPS,
    SWITCH_STEP,
    make_need_trace,
    make_trace,
)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    yield from launch()


@pytest.fixture(scope="module")
def page_url(tmp_path_factory: pytest.TempPathFactory) -> str:
    path = tmp_path_factory.mktemp("replay") / "replay.html"
    write_replay_html(make_trace(), path)
    return path.as_uri()


class Viewer:
    """A loaded page, with the console errors and requests it made."""

    def __init__(self, page: Any) -> None:
        self.page = page
        self.errors: list[str] = []
        self.requests: list[str] = []
        page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        page.on("pageerror", lambda e: self.errors.append(str(e)))
        page.on("request", lambda r: self.requests.append(r.url))

    def open(self, url: str) -> Viewer:
        self.page.goto(url)
        self.page.wait_for_selector("#viewer[data-ready='true']", timeout=10_000)
        return self

    def data(self, name: str) -> str:
        return str(self.page.get_attribute("#viewer", f"data-{name}"))

    @property
    def step(self) -> int:
        return int(self.data("step"))

    def click(self, element_id: str, times: int = 1) -> None:
        for _ in range(times):
            self.page.click(f"#{element_id}")


@pytest.fixture
def viewer(browser: Any, page_url: str) -> Iterator[Viewer]:
    context = browser.new_context(viewport={"width": 1300, "height": 950}, device_scale_factor=1)
    page = context.new_page()
    viewer = Viewer(page)
    viewer.open(page_url)
    yield viewer
    context.close()


@pytest.fixture(scope="module")
def trace() -> dict[str, np.ndarray]:
    return make_trace()


def test_page_loads_without_errors_or_requests(viewer: Viewer, page_url: str):
    assert viewer.errors == []
    assert viewer.requests == [page_url]  # nothing but the file itself
    assert viewer.step == 0
    assert viewer.data("steps") == str(STEPS)
    assert viewer.page.is_hidden("#error")
    assert viewer.page.locator("#goals tbody tr").count() == 11


def test_the_header_names_the_layout_columns_by_rows(viewer: Viewer):
    assert viewer.page.inner_text("#title") == "replay: hand10x8 (8x10)"
    assert viewer.page.inner_text("#subtitle").startswith(f"{STEPS} steps, 2 moving objects, ")


def test_the_timeline_legend_has_the_pictures_goal_colours(viewer: Viewer):
    swatches = viewer.page.eval_on_selector_all(
        "#timeline-legend .swatch", "nodes => nodes.map(n => n.style.background)"
    )
    assert swatches == [f"rgb({r}, {g}, {b})" for r, g, b in TOP_GOAL_RGB[:3]]


def test_stepping_follows_the_trace(viewer: Viewer, trace):
    goal_ids = [str(g) for g in trace["goal_ids"]]
    for step in range(1, 12):
        viewer.click("step-forward")
        assert viewer.step == step
        row, col = trace["position"][step]
        assert viewer.data("robot") == f"{row},{col}"
        motor_goal = goal_ids[trace["motor_goal"][step]]
        motor_leaf = goal_ids[trace["motor_leaf"][step]]
        assert viewer.data("motor-goal") == motor_goal
        assert viewer.data("motor-leaf") == motor_leaf
        # The highlighted rows of the goals table are the winners of the trace.
        assert viewer.page.get_attribute("#goals tr.motor-goal", "data-goal") == motor_goal
        assert viewer.page.get_attribute("#goals tr.motor-leaf", "data-goal") == motor_leaf
    viewer.click("step-back", times=3)
    assert viewer.step == 8
    assert viewer.data("motor-goal") == "collision_avoidance"
    assert viewer.errors == []


def test_gripper_winner_and_goal_values_are_shown(viewer: Viewer, trace):
    assert viewer.data("gripper-leaf") == "get_item"  # step 0: PICK at A
    viewer.click("step-forward")
    assert viewer.data("gripper-goal") == ""  # no goal acts on the gripper
    shown = viewer.page.locator("#goals tr[data-goal='power_monitor'] .num").all_inner_texts()
    expected = [trace[key][1, 5] for key in ("priority", "sensory_attention", "motor_attention",
                                             "boundary_attention")]  # fmt: skip
    assert [float(text) for text in shown] == pytest.approx(expected, abs=6e-4)


def test_jumps_to_the_next_and_previous_events(viewer: Viewer):
    viewer.click("next-collision")
    assert viewer.step == COLLISION_STEP
    assert "collision with a moving object" in viewer.page.inner_text("#status")
    viewer.click("next-switch")
    assert viewer.step == SWITCH_STEP
    assert viewer.data("motor-goal") == "power_monitor"
    viewer.click("next-docking")
    assert viewer.step == DOCK_STEP
    viewer.click("prev-delivery")
    assert viewer.step == DELIVERY_STEP
    viewer.click("prev-delivery")  # none earlier: stays, and says so
    assert viewer.step == DELIVERY_STEP
    assert "no earlier delivery" in viewer.page.inner_text("#jump-note")
    viewer.page.keyboard.press("c")
    assert viewer.step == COLLISION_STEP


def test_scrubber_and_keys_move_the_step(viewer: Viewer):
    viewer.page.fill("#scrubber", "20")
    assert viewer.step == 20
    viewer.page.keyboard.press("End")
    assert viewer.step == STEPS - 1
    viewer.page.keyboard.press("Shift+ArrowLeft")
    assert viewer.step == STEPS - 11


def test_timeline_click_goes_to_the_step_under_the_pointer(viewer: Viewer, trace):
    timeline = viewer.page.locator("#timeline")
    box = timeline.bounding_box()
    assert box is not None
    # Step t covers [t, t + 1) of the plot's width.
    left = float(timeline.get_attribute("data-plot-left") or 0)
    right = float(timeline.get_attribute("data-plot-right") or 0)
    x = box["x"] + left + (SWITCH_STEP + 0.5) / STEPS * (right - left)
    viewer.page.mouse.move(x, box["y"] + 10)
    assert viewer.page.inner_text("#timeline-hover").startswith(
        f"step {SWITCH_STEP}: Power Monitor holds the motor"
    )
    assert "switch" in viewer.page.inner_text("#timeline-hover")
    viewer.page.mouse.click(x, box["y"] + 10)
    assert viewer.step == SWITCH_STEP


def test_play_runs_to_the_end_and_stops(viewer: Viewer):
    viewer.page.select_option("#speed", "1000")
    viewer.click("play")
    viewer.page.wait_for_selector(f"#viewer[data-step='{STEPS - 1}'][data-playing='false']")
    assert viewer.errors == []


def _robot_pixel_reader(viewer: Viewer) -> Any:
    """A screenshot of the grid, read at one cell: left of its centre, inside the robot's
    disc and outside the item it may carry."""
    from PIL import Image

    grid = viewer.page.locator("#grid")
    cell_px = int(grid.get_attribute("data-cell-px") or 0)
    x0 = int(grid.get_attribute("data-origin-x") or 0)
    y0 = int(grid.get_attribute("data-origin-y") or 0)
    image = np.asarray(Image.open(io.BytesIO(grid.screenshot())).convert("RGB"))

    def pixel(cell: tuple[int, ...]) -> tuple[int, ...]:
        row, col = cell
        y, x = y0 + row * cell_px + cell_px // 2, x0 + col * cell_px + cell_px // 4
        return tuple(int(v) for v in image[y, x])

    return pixel


def test_screenshot_shows_the_robot_in_its_cell(viewer: Viewer, trace):
    viewer.click("next-collision")
    robot = tuple(int(v) for v in trace["position"][COLLISION_STEP])
    start = tuple(int(v) for v in trace["position"][0])
    pixel = _robot_pixel_reader(viewer)
    assert pixel(robot) == AGENT_RGB
    assert pixel(start) != AGENT_RGB
    viewer.click("step-forward", times=5)
    moved = tuple(int(v) for v in trace["position"][COLLISION_STEP + 5])
    pixel = _robot_pixel_reader(viewer)
    assert pixel(moved) == AGENT_RGB
    assert pixel(robot) != AGENT_RGB


def test_zoom_redraws_the_grid_at_the_chosen_cell_size(viewer: Viewer, trace):
    fit = int(viewer.page.get_attribute("#grid", "data-cell-px") or 0)
    viewer.page.select_option("#zoom", "12")
    assert viewer.page.get_attribute("#grid", "data-cell-px") == "12" != str(fit)
    box = viewer.page.locator("#grid").bounding_box()
    origin = int(viewer.page.get_attribute("#grid", "data-origin-x") or 0)
    assert box is not None and box["width"] == origin + 8 * 12 + 2  # 8 columns
    robot = tuple(int(v) for v in trace["position"][0])
    assert _robot_pixel_reader(viewer)(robot) == AGENT_RGB
    assert viewer.errors == []


def test_deep_link_to_a_step(browser: Any, page_url: str):
    context = browser.new_context()
    try:
        viewer = Viewer(context.new_page()).open(f"{page_url}#step={SWITCH_STEP}")
        assert viewer.step == SWITCH_STEP
    finally:
        context.close()


def test_a_bar_per_need_under_the_energy_s_follows_the_step(browser: Any, tmp_path: Path):
    path = tmp_path / "needs.html"
    write_replay_html(make_need_trace(), path)
    context = browser.new_context()
    try:
        viewer = Viewer(context.new_page()).open(path.as_uri())
        assert viewer.errors == []
        bars = viewer.page.locator("#needs .need")
        assert [bars.nth(i).get_attribute("data-need") for i in range(bars.count())] == [
            "energy",
            "water",
            "food",
        ]
        assert viewer.data("needs") == "water=50,food=80"
        assert "water (W)" in viewer.page.inner_text('#needs [data-need="water"] .label')
        viewer.click("next-switch")
        assert viewer.step == SWITCH_STEP
        water, food = 50 - SWITCH_STEP, 80 - 2 * SWITCH_STEP
        assert viewer.data("needs") == f"water={water},food={food}"
        assert viewer.page.inner_text('#needs [data-need="food"] .value') == f"{food} of 80"
        width = viewer.page.eval_on_selector(
            '#needs [data-need="water"] .fill', "node => node.style.width"
        )
        assert float(width.removesuffix("%")) == pytest.approx(100 * water / 50)
        legend = viewer.page.inner_text("#legend")
        assert "W water's station" in legend and "F food's station" in legend
        assert "station H" not in legend
    finally:
        context.close()


def test_page_of_a_light_trace(browser: Any, tmp_path: Path):
    path = tmp_path / "plain.html"
    write_replay_html(make_trace(detailed=False), path)
    context = browser.new_context()
    try:
        viewer = Viewer(context.new_page()).open(path.as_uri())
        assert viewer.errors == []
        assert "saved without the goals' indices" in viewer.page.inner_text("#goals-note")
        assert "moving objects not saved" in viewer.page.inner_text("#subtitle")
        viewer.click("next-switch")
        assert viewer.data("motor-goal") == "power_monitor"
    finally:
        context.close()


@pytest.fixture(scope="module")
def real_session(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, np.ndarray], str]:
    """A real session on a 7 x 15 layout, saved by the recorder and made a page by the CLI.

    Each move costs 20 energy, so Power Monitor takes the motor three times on the
    way through two deliveries; one moving object patrols across the lane.
    """
    import gymnasium as gym

    from attentional import ENV_ID
    from attentional.attentional_agent import AttentionalAgent
    from attentional.cli import main
    from attentional.sessions.session import run_session
    from attentional.sessions.trace import load_trace, save_trace
    from attentional.world.config import WorldConfig
    from attentional.world.moving import MovingObject, patrol_path
    from tests.agent.conftest import CROSSING, layout_of, value_maps_of

    layout = layout_of(CROSSING, "crossing")
    world = WorldConfig(transport_commands=2, move_cost=20)
    mobj = MovingObject(1, patrol_path((0, 7), (6, 7)), start=0)
    env = gym.make(ENV_ID, layout=layout, moving=[mobj], config=world)
    agent = AttentionalAgent(layout, value_maps_of(layout, world), world=world, seed=1)
    result = run_session(env, agent, seed=1)
    assert result.trace is not None
    folder = tmp_path_factory.mktemp("session")
    save_trace(result.trace.arrays(), folder / "trace.npz")
    assert main(["replay", str(folder / "trace.npz"), "--html", str(folder / "replay.html")]) == 0
    return load_trace(folder / "trace.npz"), (folder / "replay.html").as_uri()


def test_real_session_plays_as_recorded(browser: Any, real_session: tuple) -> None:
    trace, url = real_session
    ids = [str(g) for g in trace["goal_ids"]]
    switches = np.flatnonzero(trace["switched"])
    deliveries = np.flatnonzero(trace["delivered"])
    assert len(switches) >= 2 and len(deliveries) == 2  # what the session is chosen for
    context = browser.new_context()
    try:
        viewer = Viewer(context.new_page()).open(url)
        assert viewer.errors == []
        assert viewer.data("steps") == str(len(trace["energy"]))

        def matches(step: int) -> None:
            assert viewer.step == step
            row, col = trace["position"][step]
            assert viewer.data("robot") == f"{row},{col}"
            assert viewer.data("motor-goal") == ids[trace["motor_goal"][step]]
            assert viewer.data("motor-leaf") == ids[trace["motor_leaf"][step]]
            assert viewer.data("energy") == str(trace["energy"][step])

        for step in range(1, 6):
            viewer.click("step-forward")
            matches(step)
        for step in switches:
            viewer.click("next-switch")
            matches(int(step))
            assert viewer.data("motor-goal") == "power_monitor"
        viewer.page.keyboard.press("Home")
        for step in deliveries:
            viewer.click("next-delivery")
            matches(int(step))
        assert viewer.errors == []
    finally:
        context.close()
