"""Shared fixtures for the planning tests."""

from __future__ import annotations

import pytest

from pbd.planning import example_resolver
from pbd.planning._examples import random_constraint_set, random_region
from pbd.world import load_robot

__all__ = ["random_constraint_set", "random_region"]


@pytest.fixture(scope="session")
def albert():
    """The albert robot and its kinematics."""
    robot = load_robot("albert")
    return robot, robot.kinematics()


@pytest.fixture(scope="session")
def scene_resolver(albert):
    """Static scene frames, a bottle held at the TCP and a moved base."""
    return example_resolver(albert[1])
