"""DDMDAC sandbox: a pymunk world, scenario files and the paper's coverage reward."""

from .env import OBS_LAYOUT, OBS_LAYOUT_ID, OBS_SIZE, CoverageEnv
from .scenario import Event, Scenario, ScenarioError, load_scenario, parse_scenario
from .world import ACTIONS, STAY

__all__ = [
    "ACTIONS",
    "STAY",
    "OBS_LAYOUT",
    "OBS_LAYOUT_ID",
    "OBS_SIZE",
    "CoverageEnv",
    "Event",
    "Scenario",
    "ScenarioError",
    "load_scenario",
    "parse_scenario",
]
