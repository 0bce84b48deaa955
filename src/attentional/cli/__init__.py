"""The ``attentional`` command line: a thin face over the library.

Every command reports bad input as one line on stderr and exits with status 2;
no traceback reaches the user.
"""

from __future__ import annotations

import contextlib
import re
import signal
import sys
import threading
from collections.abc import Iterator
from types import FrameType
from typing import Any

import typer
from typer.core import TyperGroup

from attentional.cli.baseline import baseline_app
from attentional.cli.config import config_app
from attentional.cli.experiment import add_registered, experiment_app
from attentional.cli.replay import replay
from attentional.cli.rollout import rollout
from attentional.cli.show import show
from attentional.cli.simulate import simulate
from attentional.cli.sweep import sweep
from attentional.cli.train import train
from attentional.cli.value_maps import value_maps_app
from attentional.cli.world import world_app
from attentional.errors import QUOTE_LIMIT, AttentionalError, InputError, shortened


class _Interrupted(Exception):
    """Ctrl-C or SIGTERM, turned into an exception that typer does not swallow."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


_stopped_by = signal.SIGINT


class _Commands(TyperGroup):
    """The root group: a Ctrl-C anywhere below it becomes :class:`_Interrupted`.

    Typer turns a ``KeyboardInterrupt`` that reaches it into a silent exit, so
    the conversion happens here, around the command, before typer sees it.
    """

    def invoke(self, ctx: Any) -> Any:
        try:
            return super().invoke(ctx)
        except KeyboardInterrupt:
            raise _Interrupted(_stopped_by) from None


app = typer.Typer(
    cls=_Commands,
    name="attentional",
    help="The Attentional Agent with value maps (Kasderidis & Taylor).",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    # Plain help, as click writes it: "[world]" stays as written (rich would read it as
    # markup and drop it), a flag shows no value ("<bool>"), and long help wraps.
    rich_markup_mode=None,
)


@app.callback(invoke_without_command=True)
def _root(
    version: bool = typer.Option(
        False, "--version", is_eager=True, help="Print the package version and exit."
    ),
) -> None:
    """The Attentional Agent with value maps (Kasderidis & Taylor)."""
    if version:
        from attentional import __version__

        print(f"attentional {__version__}")
        raise typer.Exit(0)


world_app.command("rollout", short_help="A shortest-path baseline session, as ANSI frames.")(
    rollout
)
app.add_typer(world_app, name="world")
app.command("simulate", short_help="One session of the agent; writes its results folder.")(simulate)
app.add_typer(experiment_app, name="experiment")
app.command("train", short_help="Train value maps (SPEC 2) and judge their quality.")(train)
app.add_typer(value_maps_app, name="value-maps")
app.command("replay", short_help="A session's trace as a web page, a GIF or an MP4.")(replay)
app.add_typer(config_app, name="config")
app.add_typer(
    baseline_app, name="baseline", short_help="Train the deep-RL point of reference (PPO)."
)
app.command("sweep", short_help="A grid over config fields crossed with seeds; one table.")(sweep)
app.command("show", short_help="What a results folder is and the command that reruns it.")(show)


def _terminated(signum: int, frame: FrameType | None) -> None:
    global _stopped_by
    _stopped_by = signal.SIGTERM
    raise KeyboardInterrupt


@contextlib.contextmanager
def _sigterm_interrupts() -> Iterator[None]:
    """SIGTERM stops a command as Ctrl-C does: its workers are ended, its records kept."""
    if threading.current_thread() is not threading.main_thread():
        yield  # signal handlers belong to the main thread
        return
    global _stopped_by
    _stopped_by = signal.SIGINT
    previous = signal.signal(signal.SIGTERM, _terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; return the exit status.

    0 ok, 1 failure (a worker process killed), 2 bad input (one line on stderr),
    130 after Ctrl-C and 143 after SIGTERM (one line: ``attentional: interrupted``,
    with the hint to run an experiment again to resume it).
    """
    with _sigterm_interrupts():
        return _main(argv)


RESUMABLE = ("experiment", "sweep")
"""Commands that resume where they stopped when run again."""


OUTPUT_OPTIONS = ("--out", "--html", "--gif", "--mp4", "--png", "--screenshot")
"""Options that name an output: an empty value names none (typer would read it as ".")."""


def _refuse_empty_outputs(args: list[str]) -> None:
    for position, word in enumerate(args):
        name, is_joined, value = word.partition("=")
        if name not in OUTPUT_OPTIONS:
            continue
        given = value if is_joined else (args[position + 1] if position + 1 < len(args) else None)
        if given == "":
            raise InputError(name, "an empty path names no output; name a file or folder")


def _main(argv: list[str] | None) -> int:
    try:
        _refuse_empty_outputs(sys.argv[1:] if argv is None else argv)
        if (sys.argv[1:] if argv is None else argv)[:1] == ["experiment"]:
            add_registered()  # the experiments' modules are imported only for them
        result = app(args=argv, prog_name="attentional", standalone_mode=False)
    except typer.Exit as done:
        return int(done.exit_code)
    except (_Interrupted, typer.Abort, KeyboardInterrupt) as stop:
        args = sys.argv[1:] if argv is None else argv
        resumable = bool(args) and args[0] in RESUMABLE
        hint = ": run the same command again to resume" if resumable else ""
        print(f"attentional: interrupted{hint}", file=sys.stderr)
        signum = stop.signum if isinstance(stop, _Interrupted) else signal.SIGINT
        return 128 + int(signum)
    except typer.TyperException as error:
        # Usage errors (unknown option, bad value, missing argument): one line, status 2.
        message = error.format_message()
        if not message:  # a bare group name: its help was shown
            return 0
        ctx = getattr(error, "ctx", None)
        command = ctx.command_path if ctx is not None else "attentional"
        message = _LONG_QUOTE.sub(lambda match: f"'{shortened(match[1])}'", message)
        print(_one_line(f"{command}: {message}"), file=sys.stderr)
        return 2
    except AttentionalError as error:
        print(_one_line(str(error)), file=sys.stderr)
        return error.exit_status
    except OSError as error:  # a write no reader turned into one line: still one line
        print(_one_line(f"attentional: {error}"), file=sys.stderr)
        return 2
    return int(result) if isinstance(result, int) else 0


_LONG_QUOTE = re.compile(rf"'([^']{{{QUOTE_LIMIT + 1},}})'")


def _one_line(text: str) -> str:
    """The message as one printable line: a newline or NUL in a value shown escaped."""
    if text.isprintable():
        return text
    return "".join(char if char.isprintable() else repr(char)[1:-1] for char in text)


def run() -> None:
    """Console-script entry point."""
    sys.exit(main())
