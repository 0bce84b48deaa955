"""The bytes of a small run of each experiment, pinned: SHA-256 by file in ``pinned_bytes.json``.

Each test runs one small command in-process (``fig3``, ``forward-models``,
``ablations``, ``compare``, ``sweep``, ``benchmark``), once with 1 worker and once with 2 into
another ``--out``, and checks that both wrote the same files with the same bytes,
and that these are the pinned ones: ``{experiment: {relative path: sha256}}``, every
regular file under ``--out``, ``simulations/`` records included. A change of code
that is not meant to change any result (modules moved, renamed, split) must leave
them all as they are.

What may differ between runs or machines is not pinned as written:

- ``.attentional.lock``: the lock; it holds the running process's id.
- ``provenance.json``: pinned with its ``version`` and the ``--out`` of its
  ``command`` replaced by placeholders (a release, and where the run wrote).
- ``.attentional.json`` (the manifest): pinned with the SHA-256 it records of
  ``provenance.json`` and of ``timing.*`` replaced by a placeholder.
- ``timing.csv`` and ``timing.md`` (compare): decision times are wall-clock;
  pinned with those times replaced by a placeholder (the rules, the decision
  counts and the text stay).

The runs happen in a fresh folder that holds the compare layout and the sweep
file under relative names, so that ``config.toml`` and the records do not name
the machine's temporary folder.

The pins are the bytes of the locked releases (``requirements/dev.txt``) on
Python 3.11: elsewhere (``make test-latest``, another Python) the tests are
skipped, with the packages that differ.

**Pinning again, on purpose.** For a change that is meant to change results, run
``ATTENTIONAL_REPIN=1 .venv/bin/python -m pytest -q tests/experiments/test_pinned_bytes.py``:
each test then writes its experiment's hashes into ``pinned_bytes.json`` (sorted
keys) instead of comparing them, after checking that 1 and 2 workers agree. Review
the diff of the JSON (which files changed) and commit it with the change.
"""

from __future__ import annotations

import csv
import fcntl
import hashlib
import io
import json
import os
import re
import sys
from importlib import metadata
from pathlib import Path

import pytest
from packaging.markers import Marker

from attentional.cli import main

ROOT = Path(__file__).resolve().parents[2]
PINS = Path(__file__).with_name("pinned_bytes.json")
"""The pinned hashes: ``{experiment: {relative path: sha256}}``."""

REPIN = os.environ.get("ATTENTIONAL_REPIN") == "1"
"""``ATTENTIONAL_REPIN=1``: write the pins instead of comparing them."""

PINNED_PYTHON = (3, 11)
"""The Python the pins were made on (the lock's numpy and contourpy depend on it)."""

LANE = """\
...............
...............
A.............B
...............
.......C.......
"""
"""The compare layout: open 5x15, so that the joint rule's exact table is quick to solve."""

SWEEP = """\
[experiment]
simulations = 2
moving = 3

[training]
iterations = 400
snapshots = [200]

[world]
max_steps = 300

[sweep]
"agent.decay" = [0.1, 0.9]
level = [400, "exact"]
"""
"""A sweep of 2 x 2 points of 2 short sessions each."""

TINY = ["--simulations", "1", "--iterations", "400", "--set", "world.max_steps=200"]
"""One simulation, value maps of 400 updates, sessions of at most 200 steps."""

COMMANDS: dict[str, list[str]] = {
    "fig3": ["experiment", "fig3", *TINY],
    "forward-models": [
        "experiment",
        "forward-models",
        *TINY,
        "--set",
        "experiment.experience_levels=[0, 30]",
        "--set",
        'experiment.fm_modes=["none", "attention"]',
    ],
    "ablations": ["experiment", "ablations", *TINY],
    "compare": [
        "experiment",
        "compare",
        *TINY,
        "--rules",
        "attention,top_q,joint",
        "--set",
        'experiment.layout="lane.txt"',
        "--set",
        "experiment.bootstrap_resamples=200",
        "--set",
        "compare.timing_simulations=1",
        "--set",
        "compare.generated_layouts=0",
    ],
    "sweep": ["sweep", "sweep.toml"],
    "benchmark": [
        "experiment",
        "benchmark",
        *TINY,
        "--families",
        "needs-2",
        "--rules",
        "attention,priority",
        "--set",
        "experiment.replicate_seed=1",
        "--set",
        "experiment.bootstrap_resamples=200",
        "--set",
        "benchmark.tune_shares=[0.5]",
    ],
}
"""Each experiment's small run, without ``--out`` and ``--workers``."""

LOCK_FILE = ".attentional.lock"
MANIFEST = ".attentional.json"
PROVENANCE = "provenance.json"
WALL_CLOCK = ("timing.csv", "timing.md")
PLACEHOLDER = "-"


def _locked_releases() -> dict[str, str]:
    """``{package: version}`` of the lock (``requirements/dev.txt``) for this interpreter."""
    found = {}
    for line in (ROOT / "requirements" / "dev.txt").read_text("utf-8").splitlines():
        if not re.match(r"[A-Za-z0-9]", line):
            continue
        requirement, _, marker = line.rstrip(" \\").partition(";")
        if marker.strip() and not Marker(marker.strip()).evaluate():
            continue
        package, version = requirement.strip().split("==")
        found[_name(package)] = version
    return found


def _name(package: str) -> str:
    return re.sub(r"[-_.]+", "-", package).lower()


def _not_the_lock() -> list[str]:
    """What differs from the environment the pins were made in (empty: the same)."""
    differences = []
    if sys.version_info[:2] != PINNED_PYTHON:
        differences.append(f"Python {sys.version_info[0]}.{sys.version_info[1]}")
    locked = _locked_releases()
    for dist in metadata.distributions():
        package = _name(dist.metadata["Name"])
        if package in locked and dist.version != locked[package]:
            differences.append(f"{package} {dist.version} (the lock has {locked[package]})")
    return sorted(differences)


def _normalised(name: str, data: bytes) -> bytes:
    """A result file's bytes, with what may differ between runs or machines replaced."""
    if name == PROVENANCE:
        provenance = json.loads(data)
        assert isinstance(provenance["version"], str)
        provenance["version"] = PLACEHOLDER
        command = provenance["command"]
        command[command.index("--out") + 1] = PLACEHOLDER
        return json.dumps(provenance, indent=2).encode("utf-8")
    if name == MANIFEST:
        manifest = json.loads(data)
        files = manifest["files"]
        for written in (PROVENANCE, *WALL_CLOCK):
            if written in files:
                files[written] = PLACEHOLDER
        return json.dumps(manifest, indent=2).encode("utf-8")
    if name == "timing.csv":
        rows = list(csv.reader(io.StringIO(data.decode("utf-8"))))
        assert rows[0] == ["rule", "decisions", "us_per_decision", "low", "high"]
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerows([rows[0], *([*row[:2], *[PLACEHOLDER] * 3] for row in rows[1:])])
        return buffer.getvalue().encode("utf-8")
    if name == "timing.md":
        lines = data.decode("utf-8").split("\n")
        body = lines.index("|---|---|---|") + 1
        end = lines.index("", body)
        for at in range(body, end):
            cells = lines[at].split(" | ")
            assert len(cells) == 3 and cells[-1].endswith(" |"), lines[at]
            lines[at] = " | ".join([*cells[:2], f"{PLACEHOLDER} |"])
        return "\n".join(lines).encode("utf-8")
    return data


def result_hashes(out: Path) -> dict[str, str]:
    """SHA-256 of every regular file under ``out`` (normalised), by relative path."""
    hashes = {}
    for path in sorted(out.rglob("*")):
        name = path.relative_to(out).as_posix()
        if path.is_symlink() or not path.is_file() or name == LOCK_FILE:
            continue
        hashes[name] = hashlib.sha256(_normalised(name, path.read_bytes())).hexdigest()
    return hashes


def differences(expected: dict[str, str], found: dict[str, str]) -> list[str]:
    """The files that are missing, unexpected or of other bytes, one line each."""
    lines = [f"missing: {name}" for name in sorted(expected.keys() - found.keys())]
    lines += [f"unexpected: {name}" for name in sorted(found.keys() - expected.keys())]
    lines += [
        f"differs: {name}"
        for name in sorted(expected.keys() & found.keys())
        if expected[name] != found[name]
    ]
    return lines


def _run(experiment: str, out: str, workers: int) -> dict[str, str]:
    """The experiment's small run into ``out`` (relative to the current folder); its hashes."""
    argv = [*COMMANDS[experiment], "--out", out, "--workers", str(workers)]
    assert main(argv) == 0
    return result_hashes(Path(out))


def _repin(experiment: str, hashes: dict[str, str]) -> None:
    """Write the experiment's hashes into the pins (other experiments' are kept)."""
    with PINS.open("a+", encoding="utf-8") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)  # the other experiments may be repinned at once
        handle.seek(0)
        text = handle.read()
        pins = json.loads(text) if text.strip() else {}
        pins[experiment] = hashes
        handle.seek(0)
        handle.truncate()
        handle.write(json.dumps(pins, indent=2, sort_keys=True) + "\n")


def _pins() -> dict[str, dict[str, str]]:
    pins: dict[str, dict[str, str]] = json.loads(PINS.read_text("utf-8"))
    return pins


@pytest.mark.parametrize("experiment", sorted(COMMANDS))
def test_a_small_run_writes_the_pinned_bytes_with_1_and_2_workers(
    experiment: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    changed = _not_the_lock()
    if changed and not REPIN:
        pytest.skip(f"pins made with the lock on Python 3.11; here: {', '.join(changed)}")
    (tmp_path / "lane.txt").write_text(LANE, encoding="utf-8")
    (tmp_path / "sweep.toml").write_text(SWEEP, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    one = _run(experiment, "out", 1)
    two = _run(experiment, "runs/two-workers", 2)
    found = differences(one, two)
    assert not found, "1 and 2 workers wrote different files:\n" + "\n".join(found)
    assert "summary.json" in one and "config.toml" in one
    assert any(name.startswith("simulations/sim-") for name in one)
    if REPIN:
        _repin(experiment, one)
        return
    pinned = _pins().get(experiment)
    assert pinned is not None, f"no pins for {experiment}: run with ATTENTIONAL_REPIN=1"
    found = differences(pinned, one)
    assert not found, f"{experiment}: not the bytes of {PINS.name}:\n" + "\n".join(found)


@pytest.mark.skipif(REPIN, reason="the pins are being written")
def test_the_pins_are_of_every_experiment_and_nothing_else() -> None:
    pins = _pins()
    assert sorted(pins) == sorted(COMMANDS)
    for experiment, hashes in pins.items():
        assert PROVENANCE in hashes and MANIFEST in hashes, experiment
        assert LOCK_FILE not in hashes, experiment
        assert all(re.fullmatch(r"[0-9a-f]{64}", sha) for sha in hashes.values()), experiment
    assert PINS.read_text("utf-8") == json.dumps(pins, indent=2, sort_keys=True) + "\n"


def test_normalising_replaces_only_what_depends_on_the_run() -> None:
    provenance = {"format": 1, "version": "9.9", "command": ["attentional", "--out", "/x", "-v"]}
    text = _normalised(PROVENANCE, json.dumps(provenance).encode("utf-8"))
    command = ["attentional", "--out", "-", "-v"]
    assert json.loads(text) == {"format": 1, "version": "-", "command": command}
    manifest = {"files": {PROVENANCE: "a", "timing.md": "b", "summary.json": "c"}, "kind": "k"}
    text = _normalised(MANIFEST, json.dumps(manifest).encode("utf-8"))
    assert json.loads(text)["files"] == {PROVENANCE: "-", "timing.md": "-", "summary.json": "c"}
    timing = b"rule,decisions,us_per_decision,low,high\njoint,200,65.85,63.9,68.04\n"
    assert _normalised("timing.csv", timing) == (
        b"rule,decisions,us_per_decision,low,high\njoint,200,-,-,-\n"
    )
    table = "| rule | decisions | decision time per step (us) |\n|---|---|---|\n"
    timing_md = f"{table}| joint | 200 | 66 (64-68) |\n\nWall-clock.\n".encode()
    expected = f"{table}| joint | 200 | - |\n\nWall-clock.\n".encode()
    assert _normalised("timing.md", timing_md) == expected
    assert _normalised("summary.json", b'{"version": "9.9"}') == b'{"version": "9.9"}'
