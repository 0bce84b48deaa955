"""``attentional value-maps``: look at value-map files."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from pydantic import ValidationError
from rich.console import Console

from attentional.errors import InputError, close_match, quoted
from attentional.inputs import validation_error
from attentional.learning.config import TrainingConfig
from attentional.learning.files import ValueMap, load_value_map
from attentional.viz.tables import plural
from attentional.world.config import NeedConfig, WorldConfig
from attentional.world.layout import Layout, load_layout

value_maps_app = typer.Typer(help="Show value-map files.", no_args_is_help=True)


def _layout_of(value_map: ValueMap, path: Path, layout_option: str | None) -> Layout | None:
    """The layout to draw on: ``--layout``, else the sidecar's (goto/collect maps only)."""
    if layout_option is not None:
        return load_layout(layout_option)
    if value_map.encoding != "cell":
        return None
    source = value_map.layout_source or value_map.layout_name
    if ("/" in source or "\\" in source) and not source.endswith(".txt"):
        # A sidecar names its layout's file; one that is no layout file is not opened.
        raise InputError(
            path, f"its sidecar names {quoted(source)}, not a layout file; pass --layout NAME|PATH"
        )
    try:
        return load_layout(source)
    except InputError:
        raise InputError(
            path, f"cannot find its layout {value_map.layout_name!r}; pass --layout NAME|PATH"
        ) from None


def _world_of(value_map: ValueMap, path: Path) -> WorldConfig:
    """The world a goto map was made in: the default one, with the need of a station's map.

    Raises:
        InputError: If the sidecar's need is not a need's settings.
    """
    if value_map.need is None:
        return WorldConfig()
    try:
        return WorldConfig(needs=(NeedConfig.model_validate(value_map.need),))
    except ValidationError as error:
        raise validation_error(error, path.with_suffix(".json"), prefix=("need",)) from None


def _check_exists(file: Path) -> None:
    """Refuse a value-map file that is not there, naming the closest one beside it.

    Raises:
        InputError: ``maps/goto_b-1000000.npz: no such value-map file (did you mean ...?)``.
    """
    stem = file.with_suffix("") if file.suffix in (".npz", ".json") else file  # as the loader
    npz = stem.with_name(stem.name + ".npz")
    if npz.exists():
        return
    try:
        names = sorted(path.name for path in npz.parent.glob("*.npz"))
    except OSError:
        names = []
    match = close_match(npz.name, names)
    guess = f" (did you mean {match}?)" if match is not None else ""
    raise InputError(npz, f"no such value-map file{guess}")


@value_maps_app.command("show")
def show(
    file: Annotated[Path, typer.Argument(help="A value-map file (.npz, with its .json).")],
    png: Annotated[
        Path | None, typer.Option(help="Write a picture of the value map to this PNG.")
    ] = None,
    layout_ref: Annotated[
        str | None,
        typer.Option("--layout", help="The layout (default: the one it was made for)."),
    ] = None,
) -> None:
    """Describe a value map; with --png, draw its values and greedy moves."""
    from attentional.learning.subproblems import build_subproblem
    from attentional.learning.training import judge

    _check_exists(file)
    value_map = load_value_map(file)
    layout = _layout_of(value_map, file, layout_ref)
    if layout is not None:
        value_map = load_value_map(file, layout=layout)
    console = Console(soft_wrap=True)
    level = "exact" if value_map.iterations is None else plural(value_map.iterations, "iteration")
    values = value_map.q.max(axis=1)
    console.print(
        f"[bold]{value_map.goal}[/] on {value_map.layout_name}: {level}, {value_map.method}, "
        f"{'' if value_map.seed is None else f'seed {value_map.seed}, '}"
        f"{value_map.num_states} states x {value_map.num_actions} actions, "
        f"max_a Q from {values.min():.4g} to {values.max():.4g}"
    )
    if value_map.encoding == "cell" and layout is not None:
        try:
            training = TrainingConfig.model_validate(value_map.training)
        except ValidationError:
            training = TrainingConfig()
        world = _world_of(value_map, file)
        problem = build_subproblem(value_map.goal, layout, training, world)
        seed = value_map.seed if value_map.seed is not None else 0
        quality = judge(value_map, problem, layout, training, world, seed=seed)
        ratio = "-" if quality.path_ratio is None else f"{quality.path_ratio:.4f}"
        console.print(
            f"greedy success {quality.greedy_success:.4f} "
            f"({quality.num_successes}/{quality.num_starts} starts), path ratio {ratio}"
        )
    if png is not None:
        from attentional.agent.attention import boundary_attention
        from attentional.viz.valuemap import draw_value_map

        try:
            draw_value_map(value_map, png, layout=layout, boundary=boundary_attention)
        except OSError as error:
            raise InputError(png, f"cannot write the picture: {error.strerror or error}") from None
        console.print(f"wrote {png}")
