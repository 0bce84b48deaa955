"""``attentional world``: look at and check layouts and scenarios."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console

from attentional.errors import AttentionalError, InputError
from attentional.inputs import printable_path
from attentional.sessions.config import SEED_MAX
from attentional.viz.tables import plural
from attentional.world.config import STATION_SYMBOLS, WorldConfig
from attentional.world.generated import DEFAULT_COLS, DEFAULT_ROWS, MAX_SEED, MIN_SIDE
from attentional.world.grid import Cell

world_app = typer.Typer(
    help="Show, check and generate layouts and scenarios.", no_args_is_help=True
)


@world_app.command("show", short_help="Draw a layout and its moving objects (terminal, PNG).")
def show(
    layout_ref: Annotated[
        str | None,
        typer.Option(
            "--layout",
            help="A shipped layout name, generated:S[:RxC] or a layout file (default: the"
            " --config's experiment.layout, else fig2).",
        ),
    ] = None,
    scenario: Annotated[
        Path | None, typer.Option(help="A scenario file (overrides --layout).")
    ] = None,
    png: Annotated[
        Path | None, typer.Option(help="Also write the picture to this PNG file.")
    ] = None,
    seed: Annotated[
        int,
        typer.Option(min=0, max=SEED_MAX, help="Seed for generated moving objects, 0 to 2^32 - 1."),
    ] = 0,
    config: Annotated[
        Path | None,
        typer.Option(
            "--config",
            help="An experiment TOML: its [world] is drawn and its needs' capacities and"
            " costs listed (its experiment.layout is the layout unless --layout or"
            " --scenario names one).",
        ),
    ] = None,
) -> None:
    """Draw a layout (and its moving objects) in the terminal, and optionally as a PNG.

    The PNG has the layout's name and size, row and column numbers, a legend of
    its symbols (a need's station named after its need when --config gives it),
    and tints every moving object's path, so a scenario can be checked by eye.
    The summary line gives the shortest legs between the terminals, and from A to
    each station the layout has (W, F, H: the needs beside energy, SPEC 1.8).
    """
    from attentional.viz.ansi import render_ansi
    from attentional.world.env import GridWorldEnv
    from attentional.world.shortest import shortest_length, tour_length

    settings = None
    if config is not None:
        from attentional.sessions.config import load_config

        settings = load_config(config)
        if layout_ref is None and scenario is None:
            layout_ref = _one_layout(settings.experiment.layout)
    world_config = settings.world if settings is not None else WorldConfig()
    env = GridWorldEnv(layout=layout_ref or "fig2", scenario=scenario, config=world_config)
    env.reset(seed=seed)
    world = env.world
    assert world is not None
    layout = env.layout
    sys.stdout.write(render_ansi(world))
    a, b, c = layout.terminal_a, layout.terminal_b, layout.terminal_c
    connectivity = world_config.connectivity
    stations = "".join(
        f", A->{symbol} {shortest_length(layout, a, cell, connectivity)}"
        for symbol in STATION_SYMBOLS
        if (cell := layout.station(symbol)) is not None
    )

    def leg(start: Cell, end: Cell) -> int:
        return shortest_length(layout, start, end, connectivity)

    console = Console(soft_wrap=True)  # the summary stays one line, whatever the width
    console.print(
        f"[bold]{layout.name}[/]: {layout.num_cols}x{layout.num_rows}, "
        f"{len(layout.plus_cells)} Obj+, {len(layout.minus_cells)} Obj-, "
        f"{plural(len(world.moving_objects), 'moving object')}; "
        f"shortest A->B {leg(a, b)}, B->C {leg(b, c)}, C->A {leg(c, a)}, "
        f"round trip A->B->C->A {tour_length(layout, [a, b, c, a], connectivity)}{stations}"
    )
    if config is not None:
        for line in need_lines(world_config):
            console.print(line, markup=False, highlight=False)
    if png is not None:
        from attentional.viz.world_plot import world_picture

        world_picture(world, png)
        console.print(f"wrote {png}")


def _one_layout(layout_ref: str) -> str:
    """The config's ``experiment.layout``, refused when it names a layout per seed."""
    from attentional.world.layout import GENERATED_PREFIX

    if layout_ref.startswith(f"{GENERATED_PREFIX}seed"):
        raise InputError(
            "--config",
            f"experiment.layout is {layout_ref}, a layout per seed: name one with --layout",
        )
    return layout_ref


def need_lines(world: WorldConfig) -> list[str]:
    """Every need of ``world`` with its capacity, costs, station and reward (SPEC 1.3, 1.8).

    Energy first, then each of ``world.needs``: one line each, the name in a column.
    """
    rows = [
        (
            "energy",
            f"capacity {world.max_energy}, costs {world.move_cost} a move"
            f" ({world.idle_cost} a stay), restores {world.charge_rate} a step on C",
        )
    ]
    rows += [
        (
            need.name,
            f"capacity {need.capacity}, costs {need.step_cost} a step"
            f" and {need.move_cost} more a move, restores {need.restore_rate} a step"
            f" on {need.station} (reward {need.reward:g})",
        )
        for need in world.needs
    ]
    width = max(len(name) for name, _ in rows)
    return ["needs, energy first:", *(f"  {name:<{width}}  {text}" for name, text in rows)]


@world_app.command("check", short_help="Check layouts and scenarios: exit 0 if all are valid.")
def check(
    files: Annotated[
        list[Path],
        typer.Argument(
            help="Layout (.txt) or scenario (.toml) files, shipped layout names or generated:S."
        ),
    ],
) -> None:
    """Check layouts and scenarios: exit 0 when all are valid, 2 otherwise (a line per bad file)."""
    from attentional.world.layout import GENERATED_PREFIX, load_layout, shipped_layouts
    from attentional.world.scenario import load_scenario

    bad = 0
    for path in files:
        try:
            if path.suffix.lower() == ".toml":
                load_scenario(path)
            elif str(path) in shipped_layouts() or str(path).startswith(GENERATED_PREFIX):
                load_layout(str(path))
            else:
                if not os.path.lexists(path):  # a broken link or a loop: the reader says which
                    raise InputError(printable_path(path), "no such file")
                load_layout(path)
        except AttentionalError as error:
            bad += 1
            print(str(error), file=sys.stderr)
        else:
            print(f"{path}: ok")
    if bad:
        raise typer.Exit(2)


@world_app.command(
    "generate", short_help="Write the layout drawn from a seed (SPEC 1.6 v2), or a family's."
)
def generate(
    seed: Annotated[int, typer.Option(min=0, max=MAX_SEED, help="Seed the layout is drawn from.")],
    out: Annotated[Path, typer.Option(help="The layout file to write.")],
    rows: Annotated[
        int | None,
        typer.Option(min=MIN_SIDE, max=200, help="Grid rows (default 30; not with --family)."),
    ] = None,
    cols: Annotated[
        int | None,
        typer.Option(min=MIN_SIDE, max=200, help="Grid columns (default 50; not with --family)."),
    ] = None,
    family_name: Annotated[
        str | None,
        typer.Option(
            "--family",
            help="A world family (needs-1 .. needs-4, traffic, far-station; SPEC 1.6.1):"
            " its layout of the seed, and beside it OUT.toml, a config file of the family's"
            " settings with experiment.layout = OUT.",
        ),
    ] = None,
) -> None:
    """Write the layout drawn from a seed (SPEC 1.6 v2): same seed and size, same bytes.

    It has obstacles (blocks and walls with gaps), 3-5 Obj+, 3-5 Obj-, A and B far
    apart and C off the A-B corridor, and passes `world check`. `generated:S` (or
    `generated:S:RxC`) names the same layout wherever a layout is named.

    With --family NAME, the world family's layout of the seed (30 x 50; `generated:NAME:S`
    names it too) and OUT.toml beside it: the settings every world of the family shares,
    for --config (simulate reads its [world] and [agent]; an experiment or a sweep all of
    it, its layout included).
    """
    from attentional.io import write_text_atomic
    from attentional.world.layout import Layout, generated_layout
    from attentional.world.shortest import shortest_length

    layout: Layout
    if family_name is None:
        rows, cols = rows or DEFAULT_ROWS, cols or DEFAULT_COLS
        layout = generated_layout(seed, rows, cols)
        how = f"attentional world generate --seed {seed} --rows {rows} --cols {cols}"
        header = f"; {layout.name}: {how}\n"
    else:
        layout, header, config = _family_files(family_name, seed, out, rows, cols)
    _write(write_text_atomic, out, header + layout.to_text(), "the layout")
    a, b, c = layout.terminal_a, layout.terminal_b, layout.terminal_c
    print(
        f"wrote {out}: {layout.name}, {layout.num_cols}x{layout.num_rows}, "
        f"{len(layout.plus_cells)} Obj+, {len(layout.minus_cells)} Obj-; "
        f"shortest A->B {shortest_length(layout, a, b)}, "
        f"A->C->B {shortest_length(layout, a, c) + shortest_length(layout, c, b)}"
    )
    if family_name is not None:
        toml = out.with_suffix(".toml")
        _write(write_text_atomic, toml, config, "the config")
        print(f"wrote {toml}: the settings of family {family_name}, experiment.layout = {out}")


def _family_files(
    name: str, seed: int, out: Path, rows: int | None, cols: int | None
) -> tuple[Any, str, str]:
    """A family's layout of ``seed``, its file's header and its config file's text."""
    from attentional.world.families import family, family_config_text

    given = "--rows" if rows is not None else "--cols" if cols is not None else None
    if given is not None:
        raise InputError(given, "a family's layouts are 50x30 (columns x rows): no size for them")
    if out.suffix.lower() == ".toml":
        raise InputError("--out", "is the layout's file; its config goes beside it as .toml")
    chosen = family(name, "--family")
    layout = chosen.layout(seed)
    how = f"attentional world generate --family {name} --seed {seed}"
    header = f"; {layout.name}: {how}\n; world family {name}: its settings in {out.stem}.toml\n"
    comment = (
        f"# The settings of world family {name}, with its layout {layout.name}: {how}\n"
        "# --config of simulate reads [world] and [agent] (its layout comes with --layout);\n"
        "# an experiment or a sweep reads it all, experiment.layout a path from the working\n"
        f'# folder. experiment.layout = "generated:{name}:seed" runs simulation i on\n'
        f"# generated:{name}:(seed + i) instead.\n"
    )
    return layout, header, family_config_text(chosen, str(out), comment)


def _write(write: Any, path: Path, text: str, what: str) -> None:
    try:
        write(path, text)
    except OSError as error:
        raise InputError(path, f"cannot write {what}: {error.strerror or error}") from None
