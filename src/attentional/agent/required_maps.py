"""The value maps a part of the agent reads, and the check that they are all there.

A goal needs the maps its leaf acts with and its boundary map; an arbitration
rule needs its goals' maps and any it reads itself (the joint policy's table).
Each part says what it needs as :class:`RequiredMap` entries; the agent checks
them once, when it is built (:func:`check_value_maps`), so that a missing map is
one clear line then and not an error in the middle of a session.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

import numpy as np

from attentional.errors import InputError


class RequiredMap(NamedTuple):
    """What one value map must be.

    Attributes:
        shape: ``(states, actions)`` for this layout and world.
        needed_by: Who reads it, for the error line (``goal 'Goto A'``, ``rule 'joint'``).
    """

    shape: tuple[int, int]
    needed_by: str


def check_value_maps(
    required: Mapping[str, RequiredMap], value_maps: Mapping[str, np.ndarray]
) -> None:
    """Refuse a missing or misshapen value map, the first in ``required``'s order.

    Raises:
        InputError: One line naming the value map, who needs it and what is wrong.
    """
    for name, (shape, needed_by) in required.items():
        table = value_maps.get(name)
        if table is None:
            raise InputError("value maps", f"no value map {name!r} for {needed_by}")
        if table.shape != shape:
            raise InputError(
                "value maps",
                f"value map {name!r} has shape {table.shape}, but {needed_by} needs "
                f"{shape} (states x actions) with this layout and world",
            )
