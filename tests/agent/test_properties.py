"""Property tests: every attention index and every action index stays in [0, 1] (SPEC 3.3).

Random runs: random small maps (8- or 4-connected) or fig2 with generated moving
objects, random energies, seeds and commitment, through the env step by step.
"""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from attentional.agent.config import AgentConfig
from attentional.errors import InputError
from attentional.world.config import WorldConfig
from attentional.world.layout import Layout, load_map, parse_map
from tests.agent.conftest import Driver, Step

SETTINGS = settings(
    max_examples=20,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)

# About 75% free, 15% SObj, 5% Obj+, 5% Obj-.
FILL = "." * 15 + "#" * 3 + "+" + "-"


def _carve(grid: list[list[str]], start: tuple[int, int], goal: tuple[int, int]) -> None:
    """Clear an L-shaped path (terminals kept), so that the map is valid."""
    (r0, c0), (r1, c1) = start, goal
    step = 1 if c1 >= c0 else -1
    cells = [(r0, c) for c in range(c0, c1 + step, step)]
    step = 1 if r1 >= r0 else -1
    cells += [(r, c1) for r in range(r0, r1 + step, step)]
    for r, c in cells:
        if grid[r][c] not in "ABC":
            grid[r][c] = "."


@st.composite
def small_layouts(draw: st.DrawFn) -> Layout:
    """A valid map of 5..8 cells a side."""
    num_rows, num_cols = draw(st.integers(5, 8)), draw(st.integers(5, 8))
    size = num_rows * num_cols
    fill = draw(st.lists(st.sampled_from(FILL), min_size=size, max_size=size))
    grid = [fill[r * num_cols : (r + 1) * num_cols] for r in range(num_rows)]
    cells = st.tuples(st.integers(0, num_rows - 1), st.integers(0, num_cols - 1))
    a, b, c = draw(st.lists(cells, min_size=3, max_size=3, unique=True))
    for symbol, (r, col) in zip("ABC", (a, b, c), strict=True):
        grid[r][col] = symbol
    text = "\n".join("".join(row) for row in grid) + "\n"
    try:
        return parse_map(text, "<generated>")
    except InputError:
        _carve(grid, a, b)
        _carve(grid, a, c)
        return parse_map("\n".join("".join(row) for row in grid) + "\n", "<generated>")


def _assert_bounded(step: Step) -> None:
    for goal_id, values in step.indices.items():
        for name, value in zip(("ActInd", "S-AI", "M-AI", "B-AI"), values, strict=True):
            assert 0.0 <= value <= 1.0, (goal_id, name, value)


TOP_LEVEL = ("transport", "power_monitor", "collision_avoidance")


def _run(driver: Driver, energy: int, steps: int) -> None:
    driver.set_energy(energy)
    for _ in range(steps):
        if driver.done:
            break
        step = driver.step()
        _assert_bounded(step)
        # The motor goes to the highest action index among the goals that compete for it.
        competing = [g for g in TOP_LEVEL if g not in step.decision.suspended]
        assert step.motor_goal in competing
        assert step.action_index(step.motor_goal) == max(
            step.action_index(g) for g in competing
        )


@SETTINGS
@given(
    layout=small_layouts(),
    moving=st.integers(0, 6),
    energy=st.integers(1, 1000),
    seed=st.integers(0, 2**16),
    commitment=st.booleans(),
    connectivity=st.sampled_from([8, 4]),
)
def test_indices_stay_in_0_1_on_random_small_maps(
    layout: Layout, moving: int, energy: int, seed: int, commitment: bool, connectivity: int
) -> None:
    driver = Driver(
        layout,
        moving=moving,
        world=WorldConfig(connectivity=connectivity),
        config=AgentConfig(commitment=commitment),
        seed=seed,
    )
    _run(driver, energy, steps=60)


FIG2 = load_map("fig2")


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    moving=st.integers(5, 15),
    energy=st.integers(1, 1000),
    seed=st.integers(0, 2**16),
    commitment=st.booleans(),
)
def test_indices_stay_in_0_1_on_fig2(moving: int, energy: int, seed: int, commitment: bool) -> None:
    driver = Driver(FIG2, moving=moving, config=AgentConfig(commitment=commitment), seed=seed)
    _run(driver, energy, steps=150)
