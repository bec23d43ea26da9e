"""Where roska's data lives: ``conf/``, ``prompts/`` and ``envs_assets/``.

In a source checkout they are the top-level folders beside the ``roska`` package; a wheel
carries them inside the package (``roska/conf``...; ``pyproject.toml`` maps them there), so an
installed roska composes its config and loads its robots from any directory.
"""

from __future__ import annotations

from pathlib import Path

#: the data folders a wheel carries inside the package
DATA_DIRS: tuple[str, ...] = ("conf", "prompts", "envs_assets")


def resource_dir(name: str) -> Path:
    """The folder ``name`` (one of :data:`DATA_DIRS`): inside the installed package, or at the
    top of the checkout this package runs from.

    Raises:
        ValueError: ``name`` is not one of :data:`DATA_DIRS`.
    """
    if name not in DATA_DIRS:
        raise ValueError(f"unknown data folder {name!r}; expected one of {DATA_DIRS}")
    package = Path(__file__).resolve().parent
    inside = package / name
    return inside if inside.is_dir() else package.parent / name


__all__ = ["DATA_DIRS", "resource_dir"]
