"""SIGTERM and Ctrl-C inside each numba kernel of ``attentional train``: a prompt, clean stop.

Each run is a real process of the CLI whose kernel is wrapped to touch a
marker file at every call, so the signal is sent once the process is
between kernel calls or in one (a call lasts milliseconds, the run tens of
seconds). It must end within 3 seconds with 143 (SIGTERM) or 130 (SIGINT),
the one interrupted line, and no value-map file, whole or partial.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from attentional.learning.files import load_value_map
from tests.cli.conftest import TINY_5X5

STOP_SECONDS = 3.0
"""The most a run may take to end after the signal."""
START_SECONDS = 120.0
"""The most a run may take to reach its kernel (imports, the MDP; a loaded machine)."""

RUNNER = textwrap.dedent(
    """
    import signal
    import sys
    from pathlib import Path

    # As started from a terminal, even under a runner that ignores SIGINT (a background job).
    signal.signal(signal.SIGINT, signal.default_int_handler)

    from attentional.learning import qlearning, value_iteration
    from attentional.cli import main

    marker = Path(sys.argv[1])
    module = {"vi": value_iteration, "q": qlearning}[sys.argv[2]]
    name = {"vi": "_value_iteration_kernel", "q": "run_kernel"}[sys.argv[2]]
    kernel = getattr(module, name)

    def marked(*args):
        with marker.open("a") as calls:  # a line a call
            calls.write("call\\n")
        return kernel(*args)

    setattr(module, name, marked)
    sys.exit(main(sys.argv[3:]))
    """
)
"""Runs the CLI with the kernel ``vi`` or ``q`` wrapped to add a line to a marker at each call."""


def open_layout(size: int) -> str:
    """A square layout of floor: A top left, C bottom left, B bottom right."""
    rows = ["A" + "." * (size - 1), *["." * size] * (size - 2), "C" + "." * (size - 2) + "B"]
    return "\n".join(rows) + "\n"


# Three exact goto maps of a 200 x 200 layout, each solved twice (the map, its judge's
# reference): seconds of value iteration, a few hundred sweeps each.
SLOW_EXACT = "gamma = 0.999\nvi_tolerance = 1e-12\n"

KERNELS = {
    "value iteration": ("vi", 200, SLOW_EXACT, ["--exact", "--value-maps", "goto_A,goto_B,goto_C"]),
    "q-learning": ("q", 5, None, ["--iterations", "1000000000", "--value-maps", "goto_B"]),
    "joint value iteration": ("vi", 20, None, ["--joint", "--exact"]),
    "joint q-learning": ("q", 20, None, ["--joint", "--iterations", "100000000"]),
}


def _calls(marker) -> int:
    """The kernel calls begun so far (the marker's lines)."""
    return marker.read_text().count("\n") if marker.exists() else 0


@pytest.mark.parametrize("stop", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
@pytest.mark.parametrize("kernel", list(KERNELS))
def test_a_signal_in_a_kernel_stops_the_run_cleanly(kernel, stop, tmp_path):
    which, size, config, flags = KERNELS[kernel]
    layout = tmp_path / "layout.txt"
    layout.write_text(open_layout(size) if size > 5 else TINY_5X5)
    out = tmp_path / "maps"
    marker = tmp_path / "in-kernel"
    args = ["train", "--layout", str(layout), "--out", str(out), *flags]
    if config is not None:
        (tmp_path / "training.toml").write_text(config)
        args += ["--config", str(tmp_path / "training.toml")]
    process = subprocess.Popen(
        [sys.executable, "-c", RUNNER, str(marker), which, *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "COLUMNS": "200"},
    )
    try:
        deadline = time.monotonic() + START_SECONDS
        # Once a second call has begun, the first has returned: the kernel is compiled (a
        # numba compilation, seconds on a fresh clone, is no kernel call to interrupt).
        while not _calls(marker) >= 2 and not (which == "q" and _calls(marker) >= 1):
            assert process.poll() is None, process.communicate()
            assert time.monotonic() < deadline, "the run never reached its kernel"
            time.sleep(0.02)
        time.sleep(0.3)  # well into the kernel's calls
        assert process.poll() is None
        sent = time.monotonic()
        process.send_signal(stop)
        _, stderr = process.communicate(timeout=STOP_SECONDS)
        stopped = time.monotonic() - sent
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate()
    assert process.returncode == 128 + stop
    assert stderr == "attentional: interrupted\n"
    assert stopped < STOP_SECONDS
    # Nothing in part: beside the folder's lock, only whole pairs of maps finished before.
    names = {path.name for path in out.iterdir()}
    names -= {".attentional.lock", ".attentional.json", "quality.json"}  # and the manifest
    stems = {name.removesuffix(".npz") for name in names if name.endswith(".npz")}
    assert names == {f"{stem}{suffix}" for stem in stems for suffix in (".npz", ".json")}
    for stem in stems:
        load_value_map(out / f"{stem}.npz")
    if kernel != "value iteration":  # one kernel run: nothing finished
        assert not names
