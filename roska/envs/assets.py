"""Where the tasks' MJCF files come from: roska's own ``envs_assets/`` or an installed package."""

from __future__ import annotations

import importlib.util
import os

import gymnasium

from roska.resources import resource_dir

#: roska's own MJCF assets (``envs_assets/`` of the checkout or the installed package)
ASSETS_DIR = resource_dir("envs_assets")


def roska_asset(filename: str) -> str:
    """Path of one of roska's own MJCF files in ``envs_assets/``."""
    path = ASSETS_DIR / filename
    if not path.exists():
        raise FileNotFoundError(f"{path} not found: roska's assets live in {ASSETS_DIR}")
    return str(path)


def gymnasium_asset(filename: str) -> str:
    """Path of an MJCF file shipped in the installed ``gymnasium`` package."""
    path = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets", filename)
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path} not found: install gymnasium[mujoco] >= 1.4")
    return path


def robotics_asset(*parts: str) -> str:
    """Path of an asset shipped in the installed ``gymnasium_robotics`` package.

    The package is located without importing it (its import registers dozens of environments
    and prints a notice about its Adroit tasks).
    """
    found = importlib.util.find_spec("gymnasium_robotics")
    if found is None or not found.submodule_search_locations:
        raise FileNotFoundError("gymnasium-robotics is not installed (pip install gymnasium-robotics)")
    path = os.path.join(list(found.submodule_search_locations)[0], "envs", "assets", *parts)
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path} not found: install gymnasium-robotics >= 1.4")
    return path
