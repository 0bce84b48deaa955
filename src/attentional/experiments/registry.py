"""Every experiment, registered once: what ``attentional experiment NAME`` is built from.

An experiment is one definition (:class:`Experiment`): its name and help, its
results folder's default, how it runs on the engine (``run``: the config, the
folder and an :class:`~attentional.engine.run.EngineRun`, giving its summary or
None when stopped early), how its summary is printed (``report``), and the flags of
its own beyond the common ones (each a :class:`Flag` that becomes ``--set``
overrides). The command line builds one command per registered experiment, so a
new experiment needs no code there: define it in a module of its own and call
:func:`register` there; the shipped ones are listed once, in :data:`SHIPPED`.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rich.console import Console

from attentional.engine.run import EngineRun
from attentional.errors import InputError, known_names
from attentional.sessions.config import ExperimentConfig

SHIPPED = ("fig3", "forward_models", "ablations", "compare", "benchmark")
"""The modules of ``attentional.experiments`` that register the shipped experiments."""


@dataclass(frozen=True)
class Flag:
    """A flag of one experiment's own: ``--NAME VALUE``, turned into ``--set`` overrides.

    Attributes:
        name: The flag without its dashes (``rules`` for ``--rules``).
        help: Its help line.
        overrides: ``section.key=value`` strings for a value given (checked there: an
            :class:`~attentional.errors.InputError` names the flag).
    """

    name: str
    help: str
    overrides: Callable[[str], list[str]]

    @property
    def parameter(self) -> str:
        """The flag's name as a Python identifier (``max_steps`` for ``--max-steps``)."""
        return self.name.replace("-", "_")


@dataclass(frozen=True)
class Experiment:
    """One experiment: what runs, where its results go, how they are told.

    Attributes:
        name: The command's name (``attentional experiment NAME``) and the folder's kind.
        short_help: One line for the list of experiments.
        help: The command's help.
        run: ``run(config, out, engine_run)``: runs (or resumes) it and writes its folder;
            its summary, or None when stopped early (``EngineRun.limit``).
        report: ``report(summary, config, console)``: prints its tables.
        flags: Flags of its own, beyond those every experiment has.
        default_out: The results folder when ``--out`` is not given.
        read: ``read(out)``: what ``report`` takes, read back from a finished folder
            (checked: a bad file is one line), for ``attentional show``; None: not shown.
        settings: Its own part of the config: whole sections (``compare``) or fields
            (``experiment.fm_modes``) that no other experiment reads. Its help lists
            them, and another experiment refuses a ``--set`` of one (it would ignore it).
        defaults: Its own defaults of settings every experiment has
            (``{"experiment": {"simulations": 20}}``), laid under the config file, the
            flags and ``--set``.
    """

    name: str
    short_help: str
    help: str
    run: Callable[[ExperimentConfig, Path, EngineRun], Any]
    report: Callable[[Any, ExperimentConfig, Console], None]
    flags: tuple[Flag, ...] = field(default=())
    default_out: Path | None = None
    read: Callable[[Path], Any] | None = None
    settings: tuple[str, ...] = field(default=())
    defaults: dict[str, dict[str, Any]] = field(default_factory=dict)

    def owns(self, dotted: str) -> bool:
        """Whether ``section.field`` is one of its :attr:`settings`."""
        return any(dotted == name or dotted.startswith(f"{name}.") for name in self.settings)

    @property
    def out(self) -> Path:
        """Where its results go by default: ``runs/NAME``."""
        return self.default_out if self.default_out is not None else Path("runs") / self.name


EXPERIMENTS: dict[str, Experiment] = {}
"""Every registered experiment by name, in the order registered."""


def register(experiment: Experiment) -> Experiment:
    """Add ``experiment`` to :data:`EXPERIMENTS` (again under the same name: replaced)."""
    EXPERIMENTS[experiment.name] = experiment
    return experiment


def registered() -> dict[str, Experiment]:
    """Every experiment: the shipped ones (imported here) and any registered since."""
    for module in SHIPPED:
        importlib.import_module(f"attentional.experiments.{module}")
    return EXPERIMENTS


def owner_of(dotted: str) -> Experiment | None:
    """The experiment whose :attr:`~Experiment.settings` hold ``section.field``, if any."""
    return next((e for e in registered().values() if e.owns(dotted)), None)


def experiment(name: str) -> Experiment:
    """The experiment ``name``.

    Raises:
        InputError: No experiment has that name (the known ones are listed).
    """
    known = registered()
    if name not in known:
        raise InputError("experiment", f"unknown experiment {name!r}{known_names(name, known)}")
    return known[name]
