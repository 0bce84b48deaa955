"""Every --help says what the source says: "[world]" kept, no flag shown taking a value."""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import Any

import pytest
import typer
from typer.core import TyperGroup, TyperOption
from typer.testing import CliRunner

from attentional.cli import app
from attentional.cli.experiment import add_registered

_BRACKETED = re.compile(r"\[[a-z_]+\]")
"""A word in brackets in a help text of the source: "[world]", "[agent]", "[ours]"."""


def _commands(command: Any, path: tuple[str, ...] = ()) -> Iterator[tuple[tuple[str, ...], Any]]:
    yield path, command
    if isinstance(command, TyperGroup):
        for name, sub in command.commands.items():
            yield from _commands(sub, (*path, name))


add_registered()  # what the command line does first for `attentional experiment`
COMMANDS = dict(_commands(typer.main.get_command(app)))


def _help(path: tuple[str, ...]) -> str:
    result = CliRunner().invoke(
        app, [*path, "--help"], prog_name="attentional", env={"COLUMNS": "80"}
    )
    assert result.exit_code == 0, result.output
    return result.output


def _source_texts(command: Any) -> list[str]:
    texts = [command.help or "", command.short_help or ""]
    texts += [getattr(param, "help", None) or "" for param in command.params]
    return texts


def test_every_command_is_scanned() -> None:
    names = {" ".join(path) for path in COMMANDS}
    assert {"simulate", "train", "replay", "experiment fig3", "config keys", "world show"} <= names
    assert len(COMMANDS) >= 17


def test_the_source_has_brackets_to_look_for() -> None:
    simulate = COMMANDS[("simulate",)]
    found = {word for text in _source_texts(simulate) for word in _BRACKETED.findall(text)}
    assert {"[world]", "[agent]"} <= found


@pytest.mark.parametrize("path", list(COMMANDS), ids=lambda path: " ".join(path) or "attentional")
def test_help_keeps_every_bracketed_word_and_shows_flags_as_flags(path: tuple[str, ...]) -> None:
    command = COMMANDS[path]
    output = _help(path)
    flat = " ".join(output.split())
    for text in _source_texts(command):
        for word in _BRACKETED.findall(text):
            assert word in flat, f"{' '.join(path)}: {word} missing from --help"
    assert "<bool>" not in output
    assert "[world]" in flat or "[world]" not in " ".join(_source_texts(command))
    flags = [
        name
        for param in command.params
        if isinstance(param, TyperOption) and param.is_flag and not param.hidden
        for name in param.opts
    ]
    for name in [*flags, "--help"]:
        line = re.search(rf"^\s+{re.escape(name)}(.*)$", output, re.M)
        assert line is not None, f"{' '.join(path)}: {name} not in --help"
        rest = line.group(1).lstrip(" ,/-")
        assert not rest.startswith(("<", "BOOL", "BOOLEAN")), line.group(0)


def test_simulate_help_names_its_sections_and_its_flags() -> None:
    flat = " ".join(_help(("simulate",)).split())
    assert "its [world] and [agent] are used" in flat
    assert "--no-html Do not write the replay page (replay.html)." in flat
    assert "--no-commitment Pure per-step competition" in flat


def test_no_command_list_cuts_a_short_help() -> None:
    for path, command in COMMANDS.items():
        if not isinstance(command, TyperGroup):
            continue
        listing = _help(path).split("Commands:", 1)[1]
        for line in listing.strip().splitlines():
            assert not line.endswith("..."), f"{' '.join(path) or 'attentional'}: {line}"
            assert line.rstrip().endswith("."), line
    output = _help(("experiment",))
    assert "fig3            The paper's Fig. 3, switching and collisions." in output
