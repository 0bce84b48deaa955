"""The GridWorld of SPEC section 1: grid, objects, layouts, moving objects, dynamics, env."""

from attentional.world.config import WorldConfig
from attentional.world.dynamics import StepEvents, World
from attentional.world.families import FAMILIES, Family, family, register_family
from attentional.world.grid import Cell, Gripper, Motor, distance, moves
from attentional.world.layout import (
    Layout,
    generated_layout,
    load_layout,
    parse_layout,
    shipped_layouts,
)
from attentional.world.moving import (
    MovingObject,
    RouteChange,
    generate_moving_objects,
    loop_path,
    patrol_path,
)
from attentional.world.objects import CELL_OBJECTS, CellKind, ObservedClass
from attentional.world.routes import cell_at, with_route_changes
from attentional.world.scenario import Scenario, load_scenario, parse_scenario
from attentional.world.shortest import distances_from, shortest_length, tour_length

__all__ = [
    "CELL_OBJECTS",
    "FAMILIES",
    "Cell",
    "CellKind",
    "Family",
    "Gripper",
    "Layout",
    "Motor",
    "MovingObject",
    "ObservedClass",
    "RouteChange",
    "Scenario",
    "StepEvents",
    "World",
    "WorldConfig",
    "cell_at",
    "distance",
    "distances_from",
    "family",
    "generate_moving_objects",
    "generated_layout",
    "load_layout",
    "load_scenario",
    "loop_path",
    "moves",
    "parse_layout",
    "parse_scenario",
    "patrol_path",
    "register_family",
    "shipped_layouts",
    "shortest_length",
    "tour_length",
    "with_route_changes",
]
