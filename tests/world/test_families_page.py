"""docs/families.md says what the code does: each hypothesis, the added family, the snippets."""

from __future__ import annotations

import inspect
import re
from pathlib import Path
from typing import Any

from attentional.engine.grid import load_sweep
from attentional.sessions.simulation import layout_at_seed
from attentional.world.families import FAMILIES, family
from tests.world.test_a_new_family import lane_layout

ROOT = Path(__file__).resolve().parents[2]
PAGE = (ROOT / "docs" / "families.md").read_text(encoding="utf-8")


def _flat(text: str) -> str:
    return " ".join(text.split())


def _python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", PAGE, re.S)


def test_the_page_quotes_the_hypotheses_as_the_code_has_them() -> None:
    quoted = _flat(" ".join(line[2:] for line in PAGE.splitlines() if line.startswith("> ")))
    for name in ("needs-1", "needs-4", "traffic", "far-station"):
        assert _flat(family(name).hypothesis) in quoted, name
    assert "| `needs-1` .. `needs-4` |" in PAGE
    for name, member in FAMILIES.items():
        assert name in PAGE
        for key, value in member.overrides.items():
            if key != "world.needs":
                shown = str(value).lower() if isinstance(value, bool) else value
                assert f"`{key} = {shown}`" in PAGE, (name, key)


def test_the_family_added_on_the_page_is_the_one_the_tests_add() -> None:
    source = inspect.getsource(lane_layout)
    assert any(source in block for block in _python_blocks())


def test_the_page_s_settings_snippet_runs() -> None:
    block = next(block for block in _python_blocks() if "family_overrides" in block)
    names: dict[str, Any] = {}
    exec(block, names)
    assert names["config"].world.needs[1].name == "food"
    assert names["fields"]["world.max_energy"] == 1000


def test_the_traffic_sweep_has_the_family_s_settings() -> None:
    sweep = load_sweep(ROOT / "examples" / "traffic_sweep.toml")
    assert len(sweep.points) == 8
    for point in sweep.points:
        for key, value in family("traffic").overrides.items():
            section, field = key.split(".")
            assert getattr(getattr(point.config, section), field) == value, key
        assert layout_at_seed(point.config.experiment.layout, 3) == "generated:traffic:3"
    assert "examples/traffic_sweep.toml" in PAGE
