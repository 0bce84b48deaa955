"""``attentional train``: learn (or solve exactly) the value maps of a layout and judge them.

Everything is checked before anything is written: a bad flag, layout, config
or an unreadable ``quality.json`` in the output folder is one line on
stderr and exit status 2, and the folder is left as it was. Every file is
written atomically, and one run at a time holds the folder (its
``.attentional.lock``): a second train into it is refused naming the first's process.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from pydantic import ValidationError
from rich.console import Console
from rich.table import Table

from attentional.cli.experiment import MAX_ITERATIONS
from attentional.engine.lock import FolderLock
from attentional.engine.progress import training_progress
from attentional.errors import InputError, known_names, quoted, shortened
from attentional.inputs import validation_error
from attentional.io import check_output
from attentional.learning.levels import origin_of, prepare_folder
from attentional.learning.subproblems import goal_names
from attentional.sessions.config import SEED_MAX, load_training_config
from attentional.viz.tables import plural, print_table
from attentional.world.layout import Layout, check_stations, load_layout

if TYPE_CHECKING:
    from attentional.learning.config import TrainingConfig
    from attentional.learning.training import QualityRow
    from attentional.world.config import WorldConfig


def parse_counts(text: str, flag: str) -> list[int]:
    """Parse ``"250000,500000"`` into positive integers (underscores allowed).

    Raises:
        InputError: Naming the flag and the bad item.
    """
    counts = []
    for item in text.split(","):
        item = item.strip()
        try:
            count = int(item)
        except ValueError:
            raise InputError(flag, f"{quoted(item)} is not a whole number") from None
        if count <= 0:
            raise InputError(flag, f"{shortened(str(count))} is not a positive iteration count")
        if count > MAX_ITERATIONS:
            raise InputError(flag, f"{shortened(str(count))} is above 10^9 iterations")
        counts.append(count)
    return counts


def parse_value_map_names(
    text: str | None, layout: Layout, world: WorldConfig | None = None
) -> list[str]:
    """The value maps to train: a comma list of :func:`goal_names`, or all of them.

    In a world with needs beside energy (``world.needs``), their maps are of the list:
    each need's boundary map and the goto map to its station.

    Raises:
        InputError: For an unknown or empty value-map name, or one named twice.
    """
    known = goal_names(layout, world)
    if text is None:
        return known
    chosen: list[str] = []
    for goal in (item.strip() for item in text.split(",")):
        if goal not in known:
            raise InputError(
                "--value-maps",
                f"unknown value map {quoted(goal)}"
                + known_names(goal, known, f"value maps of {layout.name}"),
            )
        if goal in chosen:
            raise InputError("--value-maps", f"{goal} is named twice (a list of distinct maps)")
        chosen.append(goal)
    return chosen


def train(
    out: Annotated[
        Path, typer.Option("--out", help="Folder for the value-map files and quality.json.")
    ],
    layout_ref: Annotated[
        str, typer.Option("--layout", help="A shipped layout name or a layout file.")
    ] = "fig2",
    iterations: Annotated[
        int | None,
        typer.Option(min=1, help="Training iterations, 1 to 10^9 (default 1000000)."),
    ] = None,
    snapshots: Annotated[
        str | None,
        typer.Option(
            help=(
                "Comma list of iteration counts to save too (default 250000,500000,750000;"
                " defaults above --iterations are dropped, explicit ones are an error)."
            )
        ),
    ] = None,
    seed: Annotated[
        int, typer.Option(min=0, max=SEED_MAX, help="Training seed, 0 to 2^32 - 1.")
    ] = 0,
    value_maps: Annotated[
        str | None,
        typer.Option(
            "--value-maps",
            help="Comma list of value maps (goto_A, ..., energy, and the maps of"
            " world.needs; default all).",
        ),
    ] = None,
    exact: Annotated[
        bool, typer.Option("--exact", help="Write the exact value maps instead.")
    ] = False,
    config: Annotated[
        Path | None,
        typer.Option(
            "--config",
            help="Training settings: the fields alone, or an experiment config (its training"
            " and world sections).",
        ),
    ] = None,
    joint: Annotated[
        bool,
        typer.Option(
            "--joint",
            help="Write the joint policy's table (rule joint, SPEC 5) instead, at the separate"
            " maps' total updates for each level (joint-11000000.npz beside fig2's 1M maps),"
            " or joint-exact.npz with --exact.",
        ),
    ] = False,
    dry_run: Annotated[
        bool,
        typer.Option(
            "--dry-run",
            help="Print the plan (tables, their sizes, the work) and stop, writing nothing.",
        ),
    ] = False,
    memory_limit: Annotated[
        str | None,
        typer.Option(
            "--memory-limit",
            help="Refuse a run whose tables need more memory than this (8G, 512M; default half"
            " of the memory free).",
        ),
    ] = None,
) -> None:
    """Train value maps (SPEC 2): {goal}-{iterations}.npz + .json per snapshot, and quality.json.

    quality.json gets greedy success and path ratio of the goto and collect
    maps per level, and collision-free episodes and collisions per episode of
    the avoid_mobj map; entries already in it for other goals or levels are kept.
    """
    console = Console(soft_wrap=True)
    if exact and (iterations is not None or snapshots is not None):
        raise InputError("--exact", "exact value maps take no --iterations or --snapshots")
    loaded, world = load_training_config(config)
    counts = parse_counts(snapshots, "--snapshots") if snapshots is not None else None
    try:
        training, dropped = loaded.for_run(iterations, counts)
    except ValidationError as error:
        raise validation_error(error, "--iterations" if counts is None else "--snapshots") from None
    except ValueError as error:
        raise InputError("--snapshots", str(error)) from None
    if dropped:
        console.print(
            f"note: default snapshots {', '.join(map(str, dropped))} are above"
            f" {plural(training.iterations, 'iteration')}; dropped"
        )
    layout = load_layout(layout_ref)
    check_stations(layout, tuple(need.station for need in world.needs))
    if joint and value_maps is not None:
        raise InputError("--joint", "takes no --value-maps (it is one table over the whole task)")
    chosen = parse_value_map_names(value_maps, layout, world)
    check_output(out, folder=True)
    if _checked_plan(console, layout, chosen, training, world, joint, exact, dry_run, memory_limit):
        return

    from attentional.learning.training import save_value_maps

    # One run at a time in the folder: two trains would merge quality.json over each other.
    with FolderLock(out):
        origin = origin_of(layout, training, None if exact else seed)
        quality = prepare_folder(out, layout, origin)
        if joint:
            _train_joint(console, out, layout, training, world, seed, exact)
            return
        try:
            with training_progress(exact) as on_progress:
                rows = save_value_maps(
                    out, quality, layout, chosen, training, world, seed, exact, on_progress
                )
        except OSError as error:
            why = error.strerror or error
            raise InputError(out, f"cannot write the value maps: {why}") from None
        except RuntimeError as error:  # value iteration out of sweeps (vi_max_sweeps)
            raise InputError(config or "--exact", str(error)) from None
    _print_summary(console, layout, out, chosen, rows, exact, training.iterations)


LARGE_RUN_BYTES = 1 << 30
"""A run whose tables need at least this many bytes prints its plan before it starts."""


def _checked_plan(
    console: Console,
    layout: Layout,
    goals: list[str],
    training: TrainingConfig,
    world: WorldConfig,
    joint: bool,
    exact: bool,
    dry_run: bool,
    memory_limit: str | None,
) -> bool:
    """Work out the run's tables; print them if large; refuse what would not fit.

    A separate value map is at most a few MB (2.9 MB per Q table on a 200 x 200
    layout), so only the joint table is counted before a real run; with
    ``--dry-run`` every table is.

    Returns:
        Whether the run stops here (``--dry-run``).

    Raises:
        InputError: If the tables need more memory than is available (or ``--memory-limit``).
    """
    from attentional.learning.plan import (
        MEMORY_SHARE,
        available_memory,
        byte_size,
        joint_plan,
        parse_byte_size,
        separate_plan,
    )

    try:
        limit = parse_byte_size(memory_limit) if memory_limit is not None else None
    except ValueError as error:
        raise InputError("--memory-limit", str(error)) from None
    if joint:
        plan = joint_plan(layout, training, world, exact)
    elif dry_run:
        plan = separate_plan(layout, goals, training, world, exact)
    else:
        return False
    # By default a run may take half of what is free: the machine is shared (SPEC 2).
    free = available_memory()
    available = limit if limit is not None else int(free * MEMORY_SHARE)
    where = (
        "allowed by --memory-limit"
        if limit is not None
        else f"available to one run (half of the {byte_size(free)} free)"
    )
    fits = plan.peak_bytes <= available
    if dry_run or plan.peak_bytes >= LARGE_RUN_BYTES:
        what = "the joint table" if joint else f"{len(goals)} value maps"
        console.print(f"plan: {what} of {layout.name}, made one after another:")
        for line in plan.lines():
            console.print(line)
        verdict = "fits in" if fits else "does not fit in"
        console.print(f"  {verdict} the {byte_size(available)} of memory {where}")
    if dry_run:
        console.print("dry run: nothing written")
        return True
    if not fits:
        table = plan.tables[0]
        raise InputError(
            "--layout",
            f"the joint table of {layout.name} needs about {byte_size(plan.peak_bytes)}"
            f" ({table.num_states:,} states x {table.num_actions} actions x"
            f" {table.num_outcomes} outcomes), more than the {byte_size(available)} of memory"
            f" {where}: use a smaller layout, or set --memory-limit",
        )
    return False


def _train_joint(
    console: Console,
    out: Path,
    layout: Layout,
    training: TrainingConfig,
    world: WorldConfig,
    seed: int,
    exact: bool,
) -> None:
    from attentional.learning.joint_files import joint_level, save_joint_tables

    total = int(joint_level(layout, training.iterations, world))
    try:
        with training_progress(exact) as on_progress:
            made = save_joint_tables(
                out,
                layout,
                training,
                world,
                seed,
                exact,
                on_progress=lambda done: on_progress("joint", done, total),
                max_bytes=None,  # its plan checked the memory it may take (--memory-limit)
            )
    except OSError as error:
        raise InputError(out, f"cannot write the joint table: {error.strerror or error}") from None
    except RuntimeError as error:  # value iteration out of sweeps (vi_max_sweeps)
        raise InputError("--exact", str(error)) from None
    levels = ", ".join(value_map.level for value_map in made)
    console.print(f"wrote the joint table of {layout.name} ({levels}) to {out}")


def _print_summary(
    console: Console,
    layout: Layout,
    out: Path,
    goals: list[str],
    rows: list[QualityRow],
    exact: bool,
    iterations: int,
) -> None:
    maps = "exact value map" if exact else "value map"
    after = "" if exact else f" after up to {plural(iterations, 'iteration')}"
    console.print(f"wrote {plural(len(goals), maps)}{after} of {layout.name} to {out}")
    routes = [row for row in rows if "greedy_success" in row[2]]
    if routes:
        table = Table("goal", "iterations", "greedy success", "path ratio")
        for goal, level, figures in routes:
            ratio = figures["path_ratio"]
            table.add_row(
                goal,
                level,
                f"{figures['greedy_success']:.4f}",
                "-" if ratio is None else f"{ratio:.4f}",
            )
        print_table(console, table)
    dodges = [row for row in rows if "collision_free" in row[2]]
    if dodges:
        table = Table("goal", "iterations", "collision-free episodes", "collisions / episode")
        for goal, level, figures in dodges:
            table.add_row(
                goal,
                level,
                f"{figures['collision_free']:.4f}",
                f"{figures['collisions_per_episode']:.4f}",
            )
        print_table(console, table)
        console.print(
            "avoid_mobj: judged with the objects moving as the world draws them and the map"
            " read at each object's last move (SPEC 2)"
        )
