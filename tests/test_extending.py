"""docs/extending.md runs: its commands and scripts as written, its quotes as in the files."""

from __future__ import annotations

import contextlib
import io
import itertools
import re
import runpy
import shlex
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from attentional.agent.behaviours import BEHAVIOURS
from attentional.agent.route_planning import STAY
from attentional.arbitration import RULES
from attentional.cli import main
from attentional.sessions.trace import load_trace

ROOT = Path(__file__).resolve().parent.parent
GUIDE = ROOT / "docs" / "extending.md"
EXAMPLES = ROOT / "examples"

_FENCE = re.compile(r"^```(\w*)\n(.*?)^```$", re.M | re.S)
_QUOTE = re.compile(r"^[#;] (from )?(examples/[A-Za-z0-9_./-]*[A-Za-z0-9_])")


@dataclass(frozen=True)
class Block:
    """A fenced block of the guide."""

    language: str
    text: str


def _blocks() -> list[Block]:
    return [Block(m[1], m[2]) for m in _FENCE.finditer(GUIDE.read_text(encoding="utf-8"))]


def _commands(block: Block) -> list[str]:
    """The block's command lines, continuation lines joined."""
    return [line for line in block.text.replace("\\\n", " ").splitlines() if line.strip()]


@pytest.fixture
def registries() -> Iterator[None]:
    """Leave the behaviour and rule registries as they were (the examples add to them)."""
    behaviours, rules = dict(BEHAVIOURS), dict(RULES)
    yield
    BEHAVIOURS.clear()
    BEHAVIOURS.update(behaviours)
    RULES.clear()
    RULES.update(rules)


def test_the_guide_is_linked_from_the_readme() -> None:
    assert "(docs/extending.md)" in (ROOT / "README.md").read_text(encoding="utf-8")


def test_every_quoted_block_is_what_its_file_holds() -> None:
    quoted = 0
    for block in _blocks():
        found = _QUOTE.match(block.text)
        if found is None:
            continue
        quoted += 1
        text = (ROOT / found[2]).read_text(encoding="utf-8")
        if found[1]:  # "from examples/...": an excerpt, verbatim
            excerpt = block.text.split("\n", 1)[1]
            assert excerpt in text, f"the excerpt of {found[2]} is not in the file"
        else:
            assert block.text == text, f"{found[2]} differs from the guide's copy"
    assert quoted >= 6


@pytest.fixture(scope="module")
def guide_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, str]]:
    """Every command of the guide, in order, from a folder where examples/ is the repository's.

    Returns the folder and the output of every ``python examples/...`` command.
    """
    folder = tmp_path_factory.mktemp("guide")
    (folder / "examples").symlink_to(EXAMPLES)
    behaviours, rules = dict(BEHAVIOURS), dict(RULES)
    outputs: dict[str, str] = {}
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(folder)
        for block in _blocks():
            if block.language != "sh":
                continue
            for line in _commands(block):
                argv = shlex.split(line)
                if argv[0] == "attentional":
                    assert main(argv[1:]) == 0, line
                elif argv[0] == "python":
                    outputs[line] = _run_script(argv[1:], patch)
                else:
                    pytest.fail(f"the guide runs {argv[0]!r}: add it to this test")
    BEHAVIOURS.clear()
    BEHAVIOURS.update(behaviours)
    RULES.clear()
    RULES.update(rules)
    return folder, outputs


def _run_script(argv: list[str], patch: pytest.MonkeyPatch) -> str:
    patch.setattr(sys, "argv", argv)
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        runpy.run_path(argv[0], run_name="__main__")
    return printed.getvalue()


def test_the_guide_shows_what_its_scripts_print(guide_run: tuple[Path, dict[str, str]]) -> None:
    _, outputs = guide_run
    blocks = _blocks()
    shown = 0
    for before, block in itertools.pairwise(blocks):
        if before.language == "sh" and block.language == "text":
            line = _commands(before)[-1]
            assert outputs[line] == block.text, f"update the output of `{line}` in the guide"
            shown += 1
    assert shown == 4


def test_the_new_goal_takes_the_motor_where_avoid_mobj_had_it(
    guide_run: tuple[Path, dict[str, str]],
) -> None:
    folder, _ = guide_run
    held = {}
    for run in ("shipped", "keep_clear"):
        trace = load_trace(folder / "runs" / run / "trace.npz")
        goal_ids = [str(goal_id) for goal_id in trace["goal_ids"]]
        held[run] = {g: int((trace["motor_leaf"] == i).sum()) for i, g in enumerate(goal_ids)}
        assert trace["delivered"].sum() == 10
    assert "keep_clear" not in held["shipped"] and held["shipped"]["avoid_mobj"] > 0
    assert held["keep_clear"]["keep_clear"] > 0  # the new goal acted...
    assert held["keep_clear"]["avoid_mobj"] == 0  # ...in place of the one it outweighs
    assert (folder / "runs" / "keep_clear" / "replay.html").is_file()


def test_the_layout_is_one_world_check_accepts(
    guide_run: tuple[Path, dict[str, str]], capsys: pytest.CaptureFixture[str]
) -> None:
    folder, _ = guide_run
    assert main(["world", "check", str(EXAMPLES / "yard.txt")]) == 0
    assert (folder / "runs" / "yard.png").read_bytes().startswith(b"\x89PNG")
    assert (folder / "runs" / "maps" / "yard" / "goto_B-exact.npz").is_file()


def test_the_guide_writes_only_under_runs(guide_run: tuple[Path, dict[str, str]]) -> None:
    folder, _ = guide_run  # runs/ is in .gitignore: the guide's outputs stay out of git
    assert sorted(path.name for path in folder.iterdir()) == ["examples", "runs"]
    assert "runs/" in (ROOT / ".gitignore").read_text(encoding="utf-8").splitlines()


def _example(name: str) -> dict[str, object]:
    return runpy.run_path(str(EXAMPLES / name), run_name="examples")


def test_the_new_behaviour_stays_unless_an_object_is_next_to_the_robot(registries: None) -> None:
    module = _example("wait_for_gap.py")
    assert BEHAVIOURS["wait_for_gap"] is module["WaitForGap"]
    result = module["run"]()
    trace = result.trace.arrays()
    held = trace["motor_leaf"] == list(trace["goal_ids"]).index("avoid_mobj")
    assert held.sum() > 0 and result.summary["deliveries"] == 10
    # The objects the agent predicted, by step: next to the robot's cell or not.
    predicted, position = trace["mobj_predicted"], trace["position"][:, None, :]
    seen = predicted[..., 0] >= 0
    near = (seen & (np.abs(predicted - position).max(axis=2) <= 1)).any(axis=1)
    motor = trace["action"][:, 0]
    assert np.all(motor[held & ~near] == STAY)  # it waits...
    assert np.any(motor[held & near] != STAY)  # ...and dodges when it is in the way
    assert (held & ~near).sum() > 0


def test_a_misspelt_behaviour_is_refused_with_the_known_ones(registries: None) -> None:
    module = _example("wait_for_gap.py")
    from attentional.agent.tree import load_tree

    with pytest.raises(
        ValueError,
        match=r"unknown behaviour 'wait_for_gaps' \(did you mean wait_for_gap\? known: .*dock",
    ):
        module["with_behaviour"](load_tree(), "avoid_mobj", "wait_for_gaps")


def test_the_new_rule_gives_the_motor_by_the_threshold(registries: None) -> None:
    module = _example("threshold_rule.py")
    assert RULES["threshold"] is module["ThresholdRule"]
    result = module["run"]()
    trace = result.trace.arrays()
    goal_ids = list(trace["goal_ids"])
    power, transport = goal_ids.index("power_monitor"), goal_ids.index("transport")
    in_danger = trace["boundary_attention"][:, power] > 0.5
    assert np.array_equal(trace["motor_goal"] == power, in_danger)  # the rule, step by step
    assert np.all(trace["motor_goal"][~in_danger] == transport)
    assert in_danger.any() and (~in_danger).any()
    assert result.summary["deliveries"] == 10 and result.summary["recharges"] > 0
    assert str(trace["rule"]) == "threshold"
