"""What a run shows while it works: its name, its stage, counts, the time taken and left.

One row per stage, each ``KIND  STAGE  bar  DONE/TOTAL  elapsed  left``:

- ``value maps``: the sets of value maps made (``making value maps`` while one is
  being made, so that the first, often the longest wait, does not look stuck);
- ``sessions``: the records there, of all the run's;
- ``files``: the tables, pictures and summary written after the sessions.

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

FILES = "files"
"""The row of the files written after the sessions."""


def is_shown(show: bool, console: Console) -> bool:
    """Whether to draw: asked for, and the console is a terminal."""
    return show and console.is_terminal and not console.is_dumb_terminal


def progress_columns(kind: str) -> tuple[ProgressColumn, ...]:
    """The columns of a run's rows: its name, the stage, the bar, counts, elapsed, left."""
    return (
        TextColumn(f"[bold]{kind}[/]"),
        TextColumn("{task.description:<18}"),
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
    rows: list[TaskID] = []

    def on_frame(written: int, total: int) -> None:
        if not rows:
            rows.append(progress.add_task(f"{FRAMES} ({what})", total=total))
        progress.update(rows[0], completed=written)

    with progress:
        yield on_frame
