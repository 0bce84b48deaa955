"""What a simulation record must hold to be used again, and what identifies it (SPEC 4.4).

A run that resumes reads the records of the simulations already done instead
of running them. A record is used only if it is a JSON object with this run's
fingerprint and every field the summaries and ``simulations.csv`` read, with
its type: a record edited by hand, cut short or replaced is refused with one
line naming it and the first field that is wrong, before anything is written,
instead of failing half-way through the summary.
"""

from __future__ import annotations

import hashlib
import json
import stat
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from attentional.errors import InputError, quoted, shortened
from attentional.inputs import fault_message
from attentional.sessions.config import ExperimentConfig
from attentional.world.config import NEED_NAME_PATTERN

Count = Annotated[int, Field(ge=0)]


class SessionRow(BaseModel):
    """One session of a record: its summary and cycle measures, as the summaries read them."""

    model_config = ConfigDict(extra="allow", strict=True, allow_inf_nan=False, frozen=True)

    outcome: Literal["success", "truncated", "depleted"]
    deliveries: Count
    depleted: bool
    depleted_need: Annotated[str, Field(pattern=f"^$|{NEED_NAME_PATTERN}")]
    steps: Count
    recharges: Count
    switches_to_power: Count
    avoidance_activations: Count
    collisions_mobj: Count
    bumps_sobj: Count
    touches_minus: Count
    collected_plus: Count
    min_energy: int
    homeostatic_deviation: Annotated[float, Field(ge=0.0, le=1.0)]
    moving_objects: Count
    cycles: Count
    recharge_cycles: Count
    mean_recharge_cycle_length: Annotated[float, Field(ge=0.0)] | None
    shortest_length_sum: Count
    recharge_cycle_length_sum: Count
    mean_recharge_cycle_steps: Annotated[float, Field(ge=0.0)] | None
    steps_per_delivery: Annotated[float, Field(ge=0.0)] | None
    dodging_steps: Count
    stays_with_move: Count
    stays_boxed_in: Count
    switch_success: bool
    power_episodes: Count
    episodes_succeeded: Count
    episodes_uncounted: Count
    episodes_full: Count
    handovers: Count
    predictions: Count
    prediction_error_sum: Annotated[float, Field(ge=0.0)] | Count
    fm_in_range: Count
    fm_learned: Count
    fm_learned_in_range: Count


class RecordError(ValueError):
    """A record that this run cannot use: the message says what is wrong."""


NOT_IN_RECORDS = ("simulations", "replicate_seed", "trace_simulation", "bootstrap_resamples")
"""Experiment fields that change the final files but no simulation's record: a run with
more simulations, a second block of seeds, another traced simulation or more resamples
reuses the records."""


SWEEP_ONLY = (("compare", "baseline"),)
"""Fields that change how a sweep's records are paired, not a record: a finished sweep
given a baseline reuses its records."""


def fingerprint(config: ExperimentConfig, kind: str, inputs: dict[str, Any] | None = None) -> str:
    """A hash of everything a simulation's record depends on (the worker count excluded).

    ``inputs`` adds what the config only names: the contents of the layout and the
    goals tree, so that editing either file is not mistaken for the same run.
    """
    from attentional import __version__

    settings = config.model_dump(mode="json")
    for name in NOT_IN_RECORDS:
        settings["experiment"].pop(name, None)
    for section, name in SWEEP_ONLY:
        settings[section].pop(name, None)
    text = json.dumps(
        {"kind": kind, "config": settings, "inputs": inputs or {}, "version": __version__},
        sort_keys=True,
    )
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


MAX_RECORD_BYTES = 256 << 20
"""The largest simulation record read (one holding many sessions is tens of KB)."""

REDO = "delete it to run that simulation again"
"""What a message about a record that cannot be used advises."""


def read_record_file(path: Path) -> dict[str, Any]:
    """A record file's JSON object, whatever it is inside.

    Raises:
        InputError: If it cannot be read or is not a JSON object, naming it and why.
    """
    try:
        # Looked at before it is read: a pipe would wait for a writer, a device never end.
        status = path.stat()
        if not (stat.S_ISREG(status.st_mode) or stat.S_ISDIR(status.st_mode)):
            raise InputError(path, f"not a simulation record (not a regular file); {REDO}")
        if status.st_size > MAX_RECORD_BYTES:
            raise InputError(
                path, f"not a simulation record (more than {MAX_RECORD_BYTES} bytes); {REDO}"
            )
        record = json.loads(
            path.read_text(encoding="utf-8"), parse_int=_int64, parse_constant=_no_constant
        )
    except OSError as error:
        raise InputError(path, f"cannot read it: {error.strerror or error}; {REDO}") from None
    except UnicodeDecodeError:
        raise InputError(path, f"not a simulation record (not UTF-8 text); {REDO}") from None
    except json.JSONDecodeError as error:
        raise InputError(
            path, f"not a simulation record (not valid JSON: {error.msg}); {REDO}"
        ) from None
    except RecursionError:
        raise InputError(path, f"not a simulation record (nested too deeply); {REDO}") from None
    except ValueError as error:  # an integer beyond 64 bits, a NaN
        raise InputError(path, f"not a simulation record ({error}); {REDO}") from None
    if not isinstance(record, dict):
        raise InputError(path, f"not a simulation record (not a JSON object); {REDO}")
    return record


INT64 = (-(2**63), 2**63 - 1)
"""The integers a record may hold: what its table's 64-bit columns can (pyarrow refuses more)."""


def _int64(text: str) -> int:
    value = int(text)
    if not INT64[0] <= value <= INT64[1]:
        raise ValueError(f"the integer {shortened(text)} does not fit in 64 bits")
    return value


def _no_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number JSON allows")


def check_session_record(record: dict[str, Any], expected: dict[str, int]) -> None:
    """Check a one-session record (a sweep's): its identity fields and its session row.

    Args:
        record: The record, its fingerprint already checked.
        expected: The integer fields it must hold (``point``, ``simulation``, ``seed``).

    Raises:
        RecordError: Naming the first field that is missing or wrong.
    """
    for key, value in expected.items():
        found = record.get(key)
        if type(found) is not int or found != value:
            raise RecordError(f"{key}: expected {value}, found {quoted(found)}")
    used = record.get("value_maps")
    named = isinstance(used, dict) and all(isinstance(used.get(k), str) for k in ("set", "sha256"))
    if not named:
        raise RecordError(f"value_maps: expected its set and checksum, found {quoted(used)}")
    try:
        SessionRow.model_validate(record.get("session"))
    except ValidationError as error:
        first = error.errors()[0]
        where = ".".join(str(part) for part in ("session", *first["loc"]))
        raise RecordError(f"{where}: {fault_message(first)}") from None
