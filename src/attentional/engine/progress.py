"""What a run shows while it works: its name, its stage, counts, the time taken and left.

One row per stage, each ``KIND  STAGE  bar  DONE/TOTAL  elapsed  left``:

- ``value maps``: the sets of value maps made (``making value maps`` while one is
  being made, so that the first, often the longest wait, does not look stuck);
- ``sessions``: the records there, of all the run's;
- ``tables, pictures``: the tables, pictures and summary written after the sessions.

``attentional train`` shows a row per value map (:func:`training_progress`),
``replay --gif``/``--mp4`` one of frames (:func:`frames_progress`), in the same
columns.

Drawn on a terminal only: a run inside tests, or with its output sent to a file,
shows nothing (rich would print the last state of the bars there). Display only:
nothing of it reaches a results file.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator

from rich import get_console
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    ProgressColumn,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

MAKING = "making value maps"
"""The value-map row's stage while a set is being made."""

MADE = "value maps"
"""The value-map row's stage otherwise."""

SESSIONS = "sessions"
"""The sessions' row."""

FILES = "tables, pictures"
"""The row of the files written after the sessions: tables, pictures, the summary."""


def is_shown(show: bool, console: Console) -> bool:
    """Whether to draw: asked for, and the console is a terminal."""
    return show and console.is_terminal and not console.is_dumb_terminal


STAGE_WIDTH = 18
"""Characters of a row's stage: the bars of one display line up."""


def progress_columns(kind: str, stage_width: int = STAGE_WIDTH) -> tuple[ProgressColumn, ...]:
    """The columns of a run's rows: its name, the stage, the bar, counts, elapsed, left."""
    return (
        TextColumn(f"[bold]{kind}[/]"),
        TextColumn(f"{{task.description:<{stage_width}}}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
    )


class RunProgress:
    """The rows of one run (``kind``: ``"fig3"``, ``"compare"``, ``"sweep"``, ...).

    Args:
        kind: The run's name, first on every row.
        show: Draw (still only on a terminal: :func:`is_shown`).
        console: Where to draw (default: rich's console, on standard output).
    """

    def __init__(self, kind: str, show: bool = True, console: Console | None = None) -> None:
        self.console = console if console is not None else get_console()
        self.progress = Progress(
            *progress_columns(kind),
            console=self.console,
            disable=not is_shown(show, self.console),
        )
        self._sets: TaskID | None = None
        self._making: set[str] = set()
        self._sessions: TaskID | None = None
        self._is_started = False

    def start(self) -> None:
        """Start drawing (once)."""
        if not self._is_started:
            self._is_started = True
            self.progress.start()

    def close(self) -> None:
        """Stop drawing, the last state left on the terminal."""
        if self._is_started:
            self._is_started = False
            self.progress.stop()

    def value_maps(self, total: int) -> None:
        """The run makes ``total`` sets of value maps (no row when none)."""
        self.start()
        if total > 0 and self._sets is None:
            self._sets = self.progress.add_task(MADE, total=total)

    def making(self, key: str) -> None:
        """The set ``key`` is being made."""
        self._making.add(key)
        if self._sets is not None:
            self.progress.update(self._sets, description=MAKING)

    def made(self, key: str) -> None:
        """The set ``key`` is made."""
        if key not in self._making:
            return
        self._making.discard(key)
        if self._sets is not None:
            description = MAKING if self._making else MADE
            self.progress.update(self._sets, advance=1, description=description)

    def sessions(self, total: int, completed: int) -> None:
        """The run's ``total`` sessions, ``completed`` of them recorded already."""
        self.start()
        if self._sessions is None:
            self._sessions = self.progress.add_task(SESSIONS, total=total, completed=completed)

    def session_done(self) -> None:
        """One more session recorded."""
        if self._sessions is not None:
            self.progress.advance(self._sessions)

    @contextlib.contextmanager
    def files(self) -> Iterator[None]:
        """Around the files written after the sessions (one step: done when the block ends)."""
        self.start()
        row = self.progress.add_task(FILES, total=1)
        yield
        self.progress.update(row, completed=1)


class CountedRows:
    """Rows of one rich ``Progress``, told how far each is: ``rows(name, done, total)``.

    A row is added, headed ``suffix`` after its name, the first time it is told.
    """

    def __init__(self, progress: Progress, suffix: str = "") -> None:
        self.progress = progress
        self.suffix = suffix
        self._rows: dict[str, TaskID] = {}

    def __call__(self, name: str, done: int, total: int) -> None:
        """Row ``name`` is at ``done`` of ``total``."""
        if name not in self._rows:
            self._rows[name] = self.progress.add_task(name + self.suffix, total=total)
        self.progress.update(self._rows[name], completed=done)


FRAMES = "frames"
"""The row of an animation's frames (``replay --gif``/``--mp4``)."""


@contextlib.contextmanager
def frames_progress(
    what: str = "gif", show: bool = True, console: Console | None = None
) -> Iterator[Callable[[int, int], None]]:
    """One row, ``replay  frames (WHAT)  bar  DONE/TOTAL  elapsed  left``, told each frame.

    Yields:
        ``on_frame(written, total)`` for :func:`~attentional.viz.animation.write_animation`.
    """
    shown_on = console if console is not None else Console(stderr=True)
    progress = Progress(
        *progress_columns("replay"), console=shown_on, disable=not is_shown(show, shown_on)
    )
    rows = CountedRows(progress)
    with progress:
        yield lambda written, total: rows(f"{FRAMES} ({what})", written, total)


@contextlib.contextmanager
def training_progress(
    exact: bool = False, show: bool = True, console: Console | None = None
) -> Iterator[CountedRows]:
    """A row per value map, ``train  GOAL  bar  DONE/TOTAL  elapsed  left``, on standard error.

    Transient: the rows go when training ends, so that standard error ends with
    the error line of a failed run, if any.

    Args:
        exact: The maps are solved exactly (``GOAL (exact)``, counted in sweeps).
        show: Draw (still only on a terminal: :func:`is_shown`).
        console: Where to draw (default: standard error).

    Yields:
        ``on_progress(goal, done, total)``, as ``save_value_maps`` and the joint training
        call it (a :class:`CountedRows`).
    """
    shown_on = console if console is not None else Console(stderr=True)
    progress = Progress(
        *progress_columns("train", stage_width=28),  # collect_plus_13_44 (exact)
        console=shown_on,
        transient=True,
        disable=not is_shown(show, shown_on),
    )
    with progress:
        yield CountedRows(progress, " (exact)" if exact else "")
