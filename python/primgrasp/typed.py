"""Literal types for the modes and names used across primgrasp."""

from typing import Literal

Density = Literal["coarse", "default", "fine"]
PrimitiveType = Literal["box", "sphere", "cylinder", "cone"]
Outcome = Literal[
    "ok",
    "start_collision",
    "no_contact",
    "not_force_closure",
    "unreachable",
    "blocked_by_obstacle",
]
PreshapeName = Literal["spherical", "cylindrical", "precision_tip", "hook"]

DENSITIES: tuple[str, ...] = ("coarse", "default", "fine")
PRIMITIVE_TYPES: tuple[str, ...] = ("box", "sphere", "cylinder", "cone")
OUTCOMES: tuple[str, ...] = (
    "ok",
    "start_collision",
    "no_contact",
    "not_force_closure",
    "unreachable",
    "blocked_by_obstacle",
)
MATERIALS: tuple[str, ...] = (
    "frictionless",
    "glass",
    "metal",
    "plastic",
    "wood",
    "rubber",
    "stone",
)
