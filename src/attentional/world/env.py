"""The GridWorld as a Gymnasium environment (SPEC 1.7)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from attentional.errors import InputError
from attentional.world.config import MAX_MOVING_OBJECTS, WorldConfig
from attentional.world.dynamics import StepEvents, World
from attentional.world.grid import NUM_GRIPPER_ACTIONS, moves
from attentional.world.layout import Layout, check_stations, load_layout
from attentional.world.moving import (
    MAX_MOBJ_ID,
    MovingObject,
    PlacementPools,
    generate_moving_objects,
    path_fault,
    placement_pools,
)
from attentional.world.objects import NUM_OBSERVED_CLASSES, OBSERVED_OF_KIND, ObservedClass
from attentional.world.routes import MAX_ROUTE_CHANGES, draw_route_changes, route_fault
from attentional.world.scenario import Scenario, load_scenario

# Written into the window every step: plain ints convert faster than enum members.
_FREE = int(ObservedClass.FREE)
_MOBJ = int(ObservedClass.MOBJ)

ObsType = dict[str, Any]

Renderer = Callable[[World], Any]
"""Draws a world's state; what it returns is what :meth:`GridWorldEnv.render` returns
(a string for ``"ansi"``, an ``(H, W, 3)`` uint8 array for ``"rgb_array"``)."""


class GridWorldEnv(gym.Env[ObsType, np.ndarray]):
    """The robot's world: carry items from A to B, keep energy up, avoid objects.

    Args:
        layout: A shipped layout name (``"fig2"``), a layout file path, or a :class:`Layout`.
            Ignored when ``scenario`` is given.
        scenario: A scenario file path or a loaded :class:`Scenario`; it names the
            layout and lists or generates the moving objects.
        moving: Moving objects: a count to generate at each reset (0 to
            :data:`MAX_MOVING_OBJECTS`), or a sequence of :class:`MovingObject`. None: the
            scenario's, or 5-15 generated.
        config: World settings (a :class:`WorldConfig` or a dict of its fields).
        route_changes: Route changes of each generated moving object, at random steps
            in [200, 800] (SPEC 1.4 v2; :func:`~attentional.world.routes.draw_route_changes`),
            0 to :data:`MAX_ROUTE_CHANGES`. None: the scenario's ``[generate]`` value, else
            0 (a stationary world, drawn exactly as without the option).
        render_mode: ``"ansi"``, ``"rgb_array"`` or None.
        renderer: What draws the state for ``render_mode`` (required with a render mode).
            The world never draws: ``gymnasium.make(ENV_ID, render_mode=...)`` supplies
            the renderers of :mod:`attentional.viz` (see :mod:`attentional.registration`).

    Observation (a ``Dict``): ``position`` (row, col), ``energy`` (one int),
    ``carrying`` (0/1), ``deliveries``, ``window`` (the object classes of
    :class:`ObservedClass` in a square of half-width ``sensor_range`` centred
    on the agent), and the moving objects within sensor range: ``mobj_mask``,
    ``mobj_ids``, ``mobj_positions`` (fixed size, sorted by id, masked); in a world
    with needs beside energy (``world.needs``), ``needs``: their levels, in that order.

    Action: ``MultiDiscrete([9, 3])`` (``[5, 3]`` when 4-connected): the motor
    move and the gripper action.

    ``info`` holds the step's events: ``collisions_mobj`` (count),
    ``collided_ids``, ``collisions_sobj`` (0/1), ``picked``, ``delivered``,
    ``touched_plus``, ``touched_minus``, ``charged`` (energy added at C),
    ``recharge`` (first charging step of a stay), ``moved``, ``depleted``,
    ``depleted_need`` (the need at 0, energy first, or ""), ``restored`` (per need
    beside energy, the level its station added), ``deliveries``, ``steps``.
    """

    # Gymnasium declares ``metadata`` as an instance attribute, so no ClassVar here.
    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 10}  # noqa: RUF012

    def __init__(
        self,
        layout: str | Path | Layout = "fig2",
        scenario: str | Path | Scenario | None = None,
        moving: int | Sequence[MovingObject] | None = None,
        config: WorldConfig | dict[str, Any] | None = None,
        render_mode: str | None = None,
        renderer: Renderer | None = None,
        route_changes: int | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InputError("render_mode", f"unknown render mode {render_mode!r}")
        if (render_mode is None) != (renderer is None):
            raise InputError(
                "render_mode",
                "give a renderer with a render mode (gymnasium.make supplies viz's for"
                " 'ansi' and 'rgb_array')"
                if renderer is None
                else "a renderer needs a render mode ('ansi' or 'rgb_array')",
            )
        self.render_mode = render_mode
        self._renderer = renderer
        self.config = config if isinstance(config, WorldConfig) else WorldConfig(**(config or {}))
        if scenario is not None:
            loaded = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
            chosen = loaded.layout
            self._fixed_objects = loaded.moving_objects
            self._generate_count = loaded.generate_count
            scenario_changes = loaded.route_changes
        else:
            chosen = layout if isinstance(layout, Layout) else load_layout(layout)
            self._fixed_objects = None
            self._generate_count = None
            scenario_changes = 0
        layout = chosen
        self._route_changes = scenario_changes if route_changes is None else route_changes
        if (
            isinstance(self._route_changes, bool)
            or not 0 <= self._route_changes <= MAX_ROUTE_CHANGES
        ):
            raise InputError(
                "route_changes", f"{self._route_changes} is not 0 to {MAX_ROUTE_CHANGES}"
            )
        if isinstance(moving, bool):
            raise InputError("moving", "a count or a sequence of moving objects, not a bool")
        if isinstance(moving, int):
            if not 0 <= moving <= MAX_MOVING_OBJECTS:
                raise InputError("moving", f"{moving} objects is not 0 to {MAX_MOVING_OBJECTS}")
            self._fixed_objects, self._generate_count = None, moving
        elif moving is not None:
            self._fixed_objects = tuple(moving)
            if len(self._fixed_objects) > MAX_MOVING_OBJECTS:
                raise InputError("moving", f"more than {MAX_MOVING_OBJECTS} moving objects")
            ids = [obj.id for obj in self._fixed_objects]
            if len(set(ids)) != len(ids):
                duplicate = next(i for i in ids if ids.count(i) > 1)
                raise InputError(f"moving object {duplicate}", "duplicate id")
            for obj in self._fixed_objects:
                if not 0 <= obj.id <= MAX_MOBJ_ID:
                    raise InputError(f"moving object {obj.id}", f"ids are 0 to {MAX_MOBJ_ID}")
                fault = path_fault(layout, obj.path)
                message = fault[1] if fault is not None else route_fault(layout, obj)
                if message is not None:
                    raise InputError(f"moving object {obj.id}", message)
        if self._route_changes and self._fixed_objects is not None:
            raise InputError(
                "route_changes",
                "applies to generated moving objects (give listed ones their changes)",
            )
        check_stations(layout, tuple(need.station for need in self.config.needs))
        self.layout = layout
        """The static layout, known to the agent (it is what its value maps were trained on)."""
        num_rows, num_cols = layout.shape
        radius = self.config.sensor_range
        width = 2 * radius + 1
        slots = self.config.max_observed_mobjs
        num_motor = len(moves(self.config.connectivity))
        self._num_motor = num_motor
        self.action_space = spaces.MultiDiscrete([num_motor, NUM_GRIPPER_ACTIONS])
        self.observation_space = spaces.Dict(
            {
                "position": spaces.Box(0, np.array([num_rows - 1, num_cols - 1]), (2,), np.int64),
                "energy": spaces.Box(0, self.config.max_energy, (1,), np.int64),
                "carrying": spaces.Discrete(2),
                "deliveries": spaces.Discrete(self.config.transport_commands + 1),
                "window": spaces.Box(0, NUM_OBSERVED_CLASSES - 1, (width, width), np.int8),
                "mobj_mask": spaces.MultiBinary(slots),
                "mobj_ids": spaces.Box(0, MAX_MOBJ_ID, (slots,), np.int64),
                "mobj_positions": spaces.Box(0, max(num_rows, num_cols) - 1, (slots, 2), np.int64),
            }
        )
        if self.config.needs:  # the levels of the needs beside energy, in world.needs' order
            capacities = np.array([need.capacity for need in self.config.needs], dtype=np.int64)
            self.observation_space["needs"] = spaces.Box(
                0, capacities, (len(capacities),), np.int64
            )
        padded = np.full(
            (num_rows + 2 * radius, num_cols + 2 * radius), ObservedClass.OUTSIDE, dtype=np.int8
        )
        seen_as = np.array(OBSERVED_OF_KIND, dtype=np.int8)
        padded[radius : radius + num_rows, radius : radius + num_cols] = seen_as[layout.cells]
        self._padded = padded
        self._pools: PlacementPools | None = None
        self.world: World | None = None
        self._id_order: list[int] = []
        self.last_events = StepEvents()

    @property
    def moving_objects(self) -> tuple[MovingObject, ...]:
        """The moving objects of the current session (after reset)."""
        return self._require_world().moving_objects

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[ObsType, dict[str, Any]]:
        """Start a session: agent at A, full energy, no item.

        With generated moving objects, a new set is drawn from the seeded generator.

        Args:
            seed: Seeds the env's generator (moving objects, erratic pauses).
            options: Start somewhere else, for experiments and tests: ``"agent"``
                (a ``(row, col)`` cell that is not an SObj), ``"energy"`` (1 to
                ``max_energy``), ``"carrying"`` (bool).

        Raises:
            ValueError: For an unknown option or a value out of range.
        """
        super().reset(seed=seed)
        rng = self.np_random
        if self._fixed_objects is not None:
            objects = self._fixed_objects
        else:
            config = self.config
            if self._pools is None:
                self._pools = placement_pools(self.layout, self.config.connectivity)
            objects = generate_moving_objects(
                self.layout,
                rng,
                count=self._generate_count,
                count_range=(config.moving_count_min, config.moving_count_max),
                erratic_fraction=config.erratic_fraction,
                corridor_fraction=config.corridor_fraction,
                pools=self._pools,
            )
            if self._route_changes:
                # A stream of its own, spawned from the session's: the objects and the
                # erratic pauses are those of the same seed without route changes.
                changes_rng = rng.spawn(1)[0]
                objects = tuple(
                    draw_route_changes(obj, self.layout, self._route_changes, changes_rng)
                    for obj in objects
                )
        self.world = World(self.layout, objects, self.config, rng)
        self._apply_start_options(options or {})
        # The observation's MObj slots are filled in id order, whatever the order of the objects.
        self._id_order = sorted(range(len(objects)), key=lambda i: objects[i].id)
        self.last_events = StepEvents()
        return self._observation(), self._info(self.last_events)

    def _apply_start_options(self, options: dict[str, Any]) -> None:
        world = self._require_world()
        unknown = set(options) - {"agent", "energy", "carrying"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)} (agent, energy, carrying)")
        if "agent" in options:
            cell = (int(options["agent"][0]), int(options["agent"][1]))
            if self.layout.is_blocked(cell):
                raise ValueError(f"reset option agent={list(cell)} is off the grid or an SObj")
            world.agent = cell
        if "energy" in options:
            energy = int(options["energy"])
            if not 1 <= energy <= self.config.max_energy:
                raise ValueError(f"reset option energy={energy} is not 1..{self.config.max_energy}")
            world.energy = energy
        if "carrying" in options:
            world.carrying = bool(options["carrying"])

    def step(
        self, action: np.ndarray | Sequence[int]
    ) -> tuple[ObsType, SupportsFloat, bool, bool, dict[str, Any]]:
        """Apply ``(motor, gripper)`` for one step (SPEC 1.5)."""
        world = self._require_world()
        motor_part, gripper_part = action
        motor, gripper = int(motor_part), int(gripper_part)
        if not (0 <= motor < self._num_motor and 0 <= gripper < NUM_GRIPPER_ACTIONS):
            raise ValueError(f"action {list(action)} is outside {self.action_space}")
        events = world.step(motor, gripper)
        self.last_events = events
        terminated = world.is_success or world.is_depleted
        truncated = not terminated and world.is_truncated
        return self._observation(), events.reward, terminated, truncated, self._info(events)

    def render(self) -> Any:
        """The renderer's picture of the current state; None without a render mode.

        With viz's renderers: an ANSI string (``"ansi"``) or an RGB array (``"rgb_array"``).
        """
        world = self._require_world()
        return self._renderer(world) if self._renderer is not None else None

    def _require_world(self) -> World:
        if self.world is None:
            raise RuntimeError("call reset() before using the environment")
        return self.world

    def _observation(self) -> ObsType:
        world = self._require_world()
        radius = self.config.sensor_range
        row, col = world.agent
        window = self._padded[row : row + 2 * radius + 1, col : col + 2 * radius + 1].copy()
        # In sensor range: within ``radius`` in both coordinates (Chebyshev), the window.
        top, left = row - radius, col - radius
        bottom, right = row + radius, col + radius
        for r, c in world.ready_at:
            if top <= r <= bottom and left <= c <= right and not world.is_charged((r, c)):
                window[r - top, c - left] = _FREE
        objects, cells = world.moving_objects, world.mobj_cells
        seen_ids: list[int] = []
        seen_cells: list[tuple[int, int]] = []
        for i in self._id_order:
            r, c = cells[i]
            if top <= r <= bottom and left <= c <= right:
                window[r - top, c - left] = _MOBJ
                seen_ids.append(objects[i].id)
                seen_cells.append((r, c))
        slots = self.config.max_observed_mobjs
        seen = min(len(seen_ids), slots)
        mask = np.zeros(slots, dtype=np.int8)
        ids = np.zeros(slots, dtype=np.int64)
        positions = np.zeros((slots, 2), dtype=np.int64)
        if seen:
            mask[:seen] = 1
            ids[:seen] = seen_ids[:seen]
            positions[:seen] = seen_cells[:seen]
        observation = {
            "position": np.array(world.agent, dtype=np.int64),
            "energy": np.array([world.energy], dtype=np.int64),
            "carrying": np.int64(world.carrying),
            "deliveries": np.int64(min(world.deliveries, self.config.transport_commands)),
            "window": window,
            "mobj_mask": mask,
            "mobj_ids": ids,
            "mobj_positions": positions,
        }
        if world.needs:
            observation["needs"] = np.array(world.levels, dtype=np.int64)
        return observation

    def _info(self, events: StepEvents) -> dict[str, Any]:
        world = self._require_world()
        return {
            "collisions_mobj": len(events.mobj_collisions),
            "collided_ids": events.mobj_collisions,
            "collisions_sobj": int(events.bumped),
            "picked": events.picked,
            "delivered": events.delivered,
            "touched_plus": events.touched_plus,
            "touched_minus": events.touched_minus,
            "charged": events.charged,
            "recharge": events.dock_rewarded,
            "moved": events.moved,
            "depleted": events.depleted,
            "depleted_need": events.depleted_need,
            "restored": events.restored,
            "deliveries": world.deliveries,
            "steps": world.steps,
        }
