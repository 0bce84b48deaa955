"""Sweeps as separate processes, for the tests of kills: who their processes are."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from tests.experiments.runs import children

LONG_GRID = """
[sweep]
"agent.decay" = [0.1, 0.9]
level = ["exact"]
"""

LONG_BASE = """\
[experiment]
simulations = 2
moving = 3

[training]
iterations = 400
snapshots = [200]

[world]
max_steps = 5000
transport_commands = 40
"""
"""Four sessions of a few thousand steps each: seconds each, long enough to be killed."""


def start_sweep(
    path: Path, out: Path, *flags: str, env: dict[str, str] | None = None
) -> subprocess.Popen[str]:
    """``attentional sweep PATH --out OUT FLAGS`` in a new process (and session)."""
    argv = [sys.executable, "-c", "from attentional.cli import run; run()"]
    argv += ["sweep", str(path), "--out", str(out), *flags]
    return subprocess.Popen(
        argv,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        env=env,
    )


def with_tmpdir(folder: Path) -> dict[str, str]:
    """This process's environment with ``TMPDIR=folder``: where a local Ray head keeps its token."""
    return dict(os.environ, TMPDIR=str(folder))


def token_folders(folder: Path) -> list[Path]:
    """The private folders of local Ray heads' tokens in ``folder``."""
    from attentional.engine.ray_head import FOLDER_PREFIX

    return sorted(folder.glob(f"{FOLDER_PREFIX}*"))


def descendants(pid: int) -> set[int]:
    """Every live process below ``pid``."""
    found: set[int] = set()
    todo = [pid]
    while todo:
        for child in children(todo.pop()):
            if child not in found:
                found.add(child)
                todo.append(child)
    return found


def title(pid: int) -> str:
    """A process's command line (a Ray worker's is its task: ``ray::simulate``)."""
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""
