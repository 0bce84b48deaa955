"""``attentional experiment NAME``: one command per registered experiment, one results folder a run.

The commands are built from :mod:`attentional.experiments.registry`: the flags every
experiment has are written once here, an experiment's own come from its definition,
and its tables from its ``report``. A new experiment needs no code here.
"""

from __future__ import annotations

import inspect
import time
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console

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
    typer.Option(
        min=1,
        max=MAX_SIMULATIONS,
        help="Simulations per block of seeds, 1 to 10000 (default 50, or the experiment's own).",
    ),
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

_COMMON: tuple[tuple[str, Any, Any], ...] = (
    ("config", ConfigOption, None),
    ("set_", SetOption, None),
    ("simulations", SimulationsOption, None),
    ("iterations", IterationsOption, None),
    ("seed", SeedOption, None),
    ("workers", WorkersOption, None),
    ("backend", BackendOption, "local"),
    ("address", AddressOption, None),
)
"""The flags every experiment has, after ``--out`` and its own: (parameter, type, default)."""


def check_backend(backend: str, address: str | None) -> Any:
    """``--backend`` and ``--address`` checked together."""
    from attentional.errors import InputError, known_names

    if backend not in ("local", "ray"):
        known = known_names(backend, ("local", "ray"))
        raise InputError("--backend", f"unknown backend {backend!r}{known}")
    if address is not None and backend != "ray":
        raise InputError("--address", "is for --backend ray")
    if address is not None:  # its token and listener, before a folder is made
        from attentional.engine.ray_backend import check_address

        check_address(address)
    return backend


def _config(
    config: Path | None,
    overrides: list[str] | None,
    simulations: int | None,
    iterations: int | None,
    seed: int | None,
    defaults: dict[str, dict[str, Any]],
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
    return load_config(config, overrides, defaults=defaults, flags=flags)


def _check_out(out: Path) -> None:
    from attentional.io import check_output

    check_output(out, folder=True)


def _workers(workers: int | None) -> int:
    from attentional.engine.workers import default_workers

    return workers if workers is not None else min(default_workers(), MAX_WORKERS)


def _invocation(ctx: typer.Context, overrides: list[str] | None) -> Any:
    """The command line of an experiment, for its ``provenance.json``."""
    from attentional.cli.options import rerun_command
    from attentional.engine.provenance import Invocation

    return Invocation(rerun_command(ctx), tuple(overrides or ()))


def run_experiment(name: str, ctx: typer.Context, out: Path, options: dict[str, Any]) -> None:
    """Run the experiment ``name`` with the command line's options, then print its report."""
    from attentional.engine.run import EngineRun
    from attentional.experiments.registry import experiment

    definition = experiment(name)
    chosen = check_backend(options["backend"], options["address"])
    own = [
        override
        for flag in definition.flags
        if options[flag.parameter] is not None
        for override in flag.overrides(options[flag.parameter])
    ]
    overrides = [*(options["set_"] or []), *own]
    _check_owned(definition, options["set_"] or [])
    resolved = _config(
        options["config"],
        overrides,
        options["simulations"],
        options["iterations"],
        options["seed"],
        definition.defaults,
    )
    _check_out(out)
    started = time.perf_counter()
    invocation = _invocation(ctx, options["set_"])
    workers = _workers(options["workers"])
    engine_run = EngineRun(workers, True, invocation, chosen, options["address"])
    summary = definition.run(resolved, out, engine_run)
    assert summary is not None  # no limit here
    elapsed = time.perf_counter() - started
    console = Console(width=max(100, Console().width))
    definition.report(summary, resolved, console)
    console.print(f"results in {out}/ ({elapsed:.1f} s)")


def _check_owned(definition: Any, overrides: list[str]) -> None:
    """Refuse a ``--set`` of another experiment's settings: this one would ignore it."""
    from attentional.engine.record import SWEEP_ONLY
    from attentional.errors import InputError, shortened
    from attentional.experiments.registry import owner_of

    for override in overrides:
        dotted = override.split("=", 1)[0].strip()
        if tuple(dotted.split(".", 1)) in SWEEP_ONLY:
            raise InputError(
                f"--set {shortened(override)}",
                f"{dotted} is a sweep's setting (attentional sweep); {definition.name}"
                " would ignore it",
            )
        owner = owner_of(dotted)
        if owner is not None and owner.name != definition.name:
            raise InputError(
                f"--set {shortened(override)}",
                f"{dotted} is read only by `attentional experiment {owner.name}`;"
                f" {definition.name} would ignore it",
            )


def _command(
    name: str, help_text: str, default_out: Path, flags: tuple[Any, ...]
) -> Callable[..., None]:
    """The command of experiment ``name``: ``--out``, its own flags, then the common ones."""

    def command(ctx: typer.Context, **options: Any) -> None:
        run_experiment(name, ctx, options.pop("out"), options)

    keyword = inspect.Parameter.KEYWORD_ONLY
    parameters = [
        inspect.Parameter("ctx", inspect.Parameter.POSITIONAL_OR_KEYWORD, annotation=typer.Context),
        inspect.Parameter("out", keyword, default=default_out, annotation=OutOption),
    ]
    for flag in flags:
        option = Annotated[str | None, typer.Option(f"--{flag.name}", help=flag.help)]
        parameters.append(
            inspect.Parameter(flag.parameter, keyword, default=None, annotation=option)
        )
    parameters += [
        inspect.Parameter(parameter, keyword, default=default, annotation=annotation)
        for parameter, annotation, default in _COMMON
    ]
    command.__signature__ = inspect.Signature(parameters)  # type: ignore[attr-defined]
    command.__annotations__ = {p.name: p.annotation for p in parameters}
    command.__doc__ = help_text
    command.__name__ = name.replace("-", "_")
    return command


_ADDED: set[str] = set()


def add_registered() -> None:
    """Give every registered experiment its command (those added since too: a test's own)."""
    from attentional.experiments.registry import registered

    for name, definition in registered().items():
        if name in _ADDED:
            continue
        help_text = definition.help
        if definition.settings:
            named = ", ".join(
                f"{setting}.*" if "." not in setting else setting for setting in definition.settings
            )
            help_text += f"\n\nIts own settings (--set, a config file): {named}."
        command = _command(name, help_text, definition.out, definition.flags)
        experiment_app.command(name, short_help=definition.short_help)(command)
        _ADDED.add(name)
