"""``attentional experiment``: the paper's experiments, one results folder per run."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from attentional.cli.tables import print_table
from attentional.sessions.config import MAX_SIMULATIONS, SEED_MAX

experiment_app = typer.Typer(help="Reproduce the paper's experiments.", no_args_is_help=True)

MAX_ITERATIONS = 10**9
"""The most training iterations a flag asks for (a thousand times the paper's million)."""

MAX_WORKERS = 64
"""The most worker processes; a run never starts more than it has simulations to run."""

ConfigOption = Annotated[Path | None, typer.Option("--config", help="Experiment TOML file.")]
SetOption = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        metavar="<section.key=value>",
        help=(
            "Override a field: section.key=value (repeatable). A field is given once on the"
            " command line: a --set of a field that a flag also sets is refused."
        ),
    ),
]
SimulationsOption = Annotated[
    int | None,
    typer.Option(min=1, max=MAX_SIMULATIONS, help="Simulations, 1 to 10000 (default 50)."),
]
IterationsOption = Annotated[
    int | None,
    typer.Option(
        min=4,
        max=MAX_ITERATIONS,
        help="Final training iterations, 4 to 10^9; snapshots at its quarters (default 1000000).",
    ),
]
SeedOption = Annotated[
    int | None,
    typer.Option(min=0, max=SEED_MAX, help="Seed of simulation 0, 0 to 2^32 - 1 (default 0)."),
]
WorkersOption = Annotated[
    int | None,
    typer.Option(
        min=1,
        max=MAX_WORKERS,
        help="Worker processes, 1 to 64 (default: all cores; never more than the simulations"
        " left to run).",
    ),
]
OutOption = Annotated[Path, typer.Option("--out", help="Results folder (a rerun resumes).")]
BackendOption = Annotated[
    str, typer.Option(help="Where simulations run: 'local' (processes) or 'ray'.")
]
AddressOption = Annotated[
    str | None,
    typer.Option(
        help="With --backend ray: an existing cluster, 'auto' or HOST:PORT (default: a"
        " local Ray with --workers CPUs)."
    ),
]


def check_backend(backend: str, address: str | None) -> Any:
    """``--backend`` and ``--address`` checked together."""
    from attentional.errors import InputError

    if backend not in ("local", "ray"):
        raise InputError("--backend", f"unknown backend {backend!r} (known: local, ray)")
    if address is not None and backend != "ray":
        raise InputError("--address", "is for --backend ray")
    return backend


def _config(
    config: Path | None,
    overrides: list[str] | None,
    simulations: int | None,
    iterations: int | None,
    seed: int | None,
) -> Any:
    from attentional.sessions.config import load_config

    flags: dict[str, tuple[str, Any]] = {}
    if simulations is not None:
        flags["experiment.simulations"] = ("--simulations", simulations)
    if seed is not None:
        flags["experiment.seed"] = ("--seed", seed)
    if iterations is not None:
        quarters = sorted({iterations * k // 4 for k in (1, 2, 3)} - {0})
        flags["training.iterations"] = ("--iterations", iterations)
        flags["training.snapshots"] = ("--iterations", quarters)
    return load_config(config, overrides, flags=flags)


def _check_out(out: Path) -> None:
    from attentional.errors import InputError

    if out.exists() and not out.is_dir():
        raise InputError(out, "--out is not a folder")


def _workers(workers: int | None) -> int:
    from attentional.engine.workers import default_workers

    return workers if workers is not None else min(default_workers(), MAX_WORKERS)


def _invocation(ctx: typer.Context, overrides: list[str] | None) -> Any:
    """The command line of an experiment, for its ``provenance.json``."""
    from attentional.cli.options import rerun_command
    from attentional.engine.provenance import Invocation

    return Invocation(rerun_command(ctx), tuple(overrides or ()))


def _level(level: Any) -> str:
    return "exact" if level == "exact" else f"{int(level):,}"


def _number(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


@experiment_app.command("fig3", short_help="The paper's Fig. 3, switching and collisions.")
def fig3(
    ctx: typer.Context,
    out: OutOption = Path("runs/fig3"),
    config: ConfigOption = None,
    set_: SetOption = None,
    simulations: SimulationsOption = None,
    iterations: IterationsOption = None,
    seed: SeedOption = None,
    workers: WorkersOption = None,
    backend: BackendOption = "local",
    address: AddressOption = None,
) -> None:
    """Fig. 3 (ratio against training), switching and collisions (SPEC 4.1, 4.2)."""
    from attentional.engine.run import EngineRun
    from attentional.experiments.fig3 import run_fig3

    chosen = check_backend(backend, address)
    resolved = _config(config, set_, simulations, iterations, seed)
    _check_out(out)
    started = time.perf_counter()
    invocation = _invocation(ctx, set_)
    summary = run_fig3(
        resolved, out, EngineRun(_workers(workers), True, invocation, chosen, address)
    )
    assert summary is not None
    elapsed = time.perf_counter() - started
    console = Console(width=max(100, Console().width))
    table = Table(title=f"Fig. 3: {summary['simulations']} simulations on {summary['layout']}")
    for column in (
        "level",
        "ratio",
        "95% CI",
        "mean of ratios",
        "vs shortest",
        "n",
        "deliveries",
        "switching",
        "P(coll)",
        "coll/1k",
    ):
        table.add_column(column, justify="right")
    for row in summary["fig3"]:
        key = str(row["iterations"])
        interval = (
            f"{_number(row['ci_low'])}-{_number(row['ci_high'])}"
            if row["ci_low"] is not None
            else "-"
        )
        table.add_row(
            _level(row["iterations"]),
            _number(row["ratio"]),
            interval,
            _number(row["mean_of_ratios"]),
            _number(row["mean_ratio_shortest"]),
            str(row["simulations_with_recharge"]),
            _number(row["mean_deliveries"], 2),
            _number(summary["switching"][key]["switching_success"], 2),
            _number(summary["collision_probability"][key], 2),
            _number(summary["collisions_per_1000_steps"][key], 2),
        )
    print_table(console, table)
    console.print(
        "ratio: mean over the n simulations of the exact maps' mean recharge-cycle length, over"
        " the same at this level (the paper's Fig. 3, pooled); mean of ratios: of the"
        " per-simulation ratios;\nvs shortest: BFS shortest / actual; n: simulations with a"
        " recharge cycle in both runs; switching: share of simulations with at least one"
        " Power Monitor episode, every one closed by Transport after energy was gained, never"
        " depleted."
    )
    console.print(f"results in {out}/ ({elapsed:.1f} s)")


@experiment_app.command(
    "forward-models", short_help="Forward-model error and collisions against experience."
)
def forward_models(
    ctx: typer.Context,
    out: OutOption = Path("runs/forward-models"),
    config: ConfigOption = None,
    set_: SetOption = None,
    simulations: SimulationsOption = None,
    iterations: IterationsOption = None,
    seed: SeedOption = None,
    workers: WorkersOption = None,
    backend: BackendOption = "local",
    address: AddressOption = None,
) -> None:
    """Forward-model error and collisions against the robot's own experience (SPEC 4.3)."""
    from attentional.engine.run import EngineRun
    from attentional.experiments.forward_models import run_forward_models

    chosen = check_backend(backend, address)
    resolved = _config(config, set_, simulations, iterations, seed)
    _check_out(out)
    started = time.perf_counter()
    invocation = _invocation(ctx, set_)
    summary = run_forward_models(
        resolved, out, EngineRun(_workers(workers), True, invocation, chosen, address)
    )
    assert summary is not None
    elapsed = time.perf_counter() - started
    console = Console(width=max(100, Console().width))
    for world, modes in summary["forward_models"].items():
        table = Table(
            title=f"Forward models, {world}: {summary['simulations']} simulations, value maps"
            f" at {summary['value_maps_level']:,} iterations"
        )
        table.add_column("learning")
        for entry in next(iter(modes.values())):
            table.add_column(f"{entry['experience']}", justify="right")
        for mode, entries in modes.items():
            table.add_row(
                mode,
                *(
                    f"{_number(e['one_step_error'])} / {_number(e['collisions_per_1000_steps'], 2)}"
                    for e in entries
                ),
            )
        print_table(console, table)
    console.print(
        "columns: steps of experience before the counted session; cells: mean one-step"
        " prediction error of the objects in range (cells) / MObj collisions per 1000 steps."
    )
    console.print(f"results in {out}/ ({elapsed:.1f} s)")


@experiment_app.command(
    "ablations", short_help="What each mechanism contributes: one change a row."
)
def ablations(
    ctx: typer.Context,
    out: OutOption = Path("runs/ablations"),
    config: ConfigOption = None,
    set_: SetOption = None,
    simulations: SimulationsOption = None,
    iterations: IterationsOption = None,
    seed: SeedOption = None,
    workers: WorkersOption = None,
    backend: BackendOption = "local",
    address: AddressOption = None,
) -> None:
    """What each mechanism contributes: one change from the default per row (SPEC 4.5)."""
    from attentional.engine.run import EngineRun
    from attentional.experiments.ablations import COLUMNS, NOT_RUN, run_ablations

    chosen = check_backend(backend, address)
    resolved = _config(config, set_, simulations, iterations, seed)
    _check_out(out)
    started = time.perf_counter()
    invocation = _invocation(ctx, set_)
    table_rows = run_ablations(
        resolved, out, EngineRun(_workers(workers), True, invocation, chosen, address)
    )
    assert table_rows is not None
    elapsed = time.perf_counter() - started
    console = Console(width=max(140, Console().width))
    table = Table(title=f"Ablations: {resolved.experiment.simulations} simulations")
    headers = {
        "variant": "variant",
        "level": "level",
        "ratio": "ratio",
        "n": "n",
        "deliveries": "deliv.",
        "depleted": "depleted",
        "switching_success": "switching",
        "handovers_per_recharge": "handovers/rech.",
        "collisions_per_1000_steps": "coll/1k",
        "bumps_sobj": "SObj",
        "touches_minus": "Obj-",
        "steps": "steps",
    }
    for key in headers:
        table.add_column(headers[key], justify="left" if key == "variant" else "right")
    for row in table_rows:
        cells = []
        for key in headers:
            value = row[key]
            if key in ("variant", "level", "n"):
                cells.append(_level(value) if key == "level" else str(value))
            elif NOT_RUN in row:
                cells.append("not run" if key == "ratio" else "-")
            elif key == "steps":
                cells.append(f"{value:.0f}")
            else:
                cells.append(_number(value, 3 if key == "ratio" else 2))
        table.add_row(*cells)
    print_table(console, table)
    skipped = {row["variant"]: row[NOT_RUN] for row in table_rows if NOT_RUN in row}
    for variant, why in skipped.items():
        console.print(f"variant {variant} not run: {why}")
    console.print(
        f"ratio: against the default's exact run; columns of {len(COLUMNS)} in ablations.csv."
    )
    console.print(f"results in {out}/ ({elapsed:.1f} s)")


def _rules_flag(rules: str | None) -> list[str]:
    """``--rules a,b`` as a ``compare.rules`` override (every name checked)."""
    if rules is None:
        return []
    from attentional.arbitration import check_rule
    from attentional.errors import InputError, quoted

    names = [name.strip() for name in rules.split(",")]
    if not all(names):
        raise InputError("--rules", f"expected rule names separated by commas, not {quoted(rules)}")
    for name in names:
        check_rule(name, "--rules")
    return [f"compare.rules={names!r}".replace("'", '"')]


@experiment_app.command("compare", short_help="The arbitration rules side by side (SPEC 5.1).")
def compare(
    ctx: typer.Context,
    out: OutOption = Path("runs/compare"),
    rules: Annotated[
        str | None,
        typer.Option(help="Rules to compare, separated by commas (default: every known rule)."),
    ] = None,
    config: ConfigOption = None,
    set_: SetOption = None,
    simulations: SimulationsOption = None,
    iterations: IterationsOption = None,
    seed: SeedOption = None,
    workers: WorkersOption = None,
    backend: BackendOption = "local",
    address: AddressOption = None,
) -> None:
    """The arbitration rules side by side, with robustness studies (SPEC 5.1)."""
    from attentional.engine.run import EngineRun
    from attentional.experiments.compare import run_compare
    from attentional.experiments.compare_report import COLUMNS, digits_of, level_label

    chosen = check_backend(backend, address)
    resolved = _config(config, [*(set_ or []), *_rules_flag(rules)], simulations, iterations, seed)
    _check_out(out)
    started = time.perf_counter()
    invocation = _invocation(ctx, set_)
    summary = run_compare(
        resolved, out, EngineRun(_workers(workers), True, invocation, chosen, address)
    )
    assert summary is not None
    elapsed = time.perf_counter() - started
    console = Console(width=max(140, Console().width))
    timing = {row["rule"]: row for row in summary["timing"]}
    for entry in summary["studies"].values():
        table = Table(title=f"{entry['title']} ({entry['simulations']} simulations)")
        for heading in ("rule", "maps", *(label for _, label in COLUMNS)):
            table.add_column(heading, justify="right")
        if entry is summary["studies"].get("default"):
            table.add_column("us/step", justify="right")
        for rule, levels in entry["rules"].items():
            for level, measures in levels.items():
                cells = [_number(measures[name]["value"], digits_of(name)) for name, _ in COLUMNS]
                if entry is summary["studies"].get("default"):
                    row = timing.get(rule)
                    cells.append(_number(row["us_per_decision"], 0) if row else "-")
                table.add_row(rule, level_label(level), *cells)
        print_table(console, table)
    for study, why in summary["skipped"].items():
        console.print(f"study {study} skipped: {why}")
    for study, entry in summary["studies"].items():
        for rule, why in entry["skipped_rules"].items():
            console.print(f"rule {rule} not run in study {study}: {why}")
    console.print(
        "means over simulations (95% bootstrap intervals in compare.md); full sessions: 10"
        " deliveries without depletion; us/step: wall-clock decision time (timing.md)."
    )
    console.print(f"results in {out}/ ({elapsed:.1f} s)")
