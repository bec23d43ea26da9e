"""torchrl loggers for training records (CSV, TensorBoard or Weights & Biases, under a run dir).

:func:`make_logger_for` builds them; :func:`log_text`, :func:`log_hparams` and
:func:`close_logger` speak to any of them (or a :class:`TeeLogger` of several, or ``None``).
"""

from __future__ import annotations

import importlib.util
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from roska.config import ConfigError

#: what ``logger=wandb`` needs, named in the error when it is missing
WANDB_EXTRA = "logger=wandb needs the wandb package: pip install 'roska[wandb]' (or pip install wandb)"


class TeeLogger:
    """Fans one call out to several torchrl loggers."""

    def __init__(self, loggers: list) -> None:
        self.loggers = loggers

    def log_scalar(self, name: str, value: float, step: int | None = None) -> None:
        for lg in self.loggers:
            lg.log_scalar(name, value, step=step)

    def log_hparams(self, cfg: dict[str, Any]) -> None:
        for lg in self.loggers:
            lg.log_hparams(cfg)

    def close(self) -> None:
        for lg in self.loggers:
            close_logger(lg)


def make_logger_for(kind: str, run_dir: Path) -> Any:
    """``csv`` | ``tensorboard`` | ``both`` | ``wandb`` | ``none`` torchrl logger(s) under ``run_dir``.

    ``wandb``: torchrl's ``WandbLogger``, its files under ``run_dir/wandb``; offline (nothing
    sent) when ``WANDB_MODE`` is ``offline`` or ``dryrun``; project ``WANDB_PROJECT`` (default
    ``roska``). The environment is only read here.

    Raises:
        ConfigError: ``wandb`` without the ``wandb`` package (names the extra).
        ValueError: an unknown kind.
    """
    if kind == "none":
        return None
    if kind == "wandb":
        return _wandb_logger(run_dir)
    from torchrl.record.loggers import CSVLogger, TensorboardLogger

    loggers = []
    if kind in ("csv", "both"):
        loggers.append(CSVLogger(exp_name="logs", log_dir=str(run_dir)))
    if kind in ("tensorboard", "both"):
        loggers.append(TensorboardLogger(exp_name="tb", log_dir=str(run_dir)))
    if not loggers:
        raise ValueError(f"logger must be csv, tensorboard, both, wandb or none, got {kind!r}")
    return loggers[0] if len(loggers) == 1 else TeeLogger(loggers)


def wandb_available() -> bool:
    """Whether the ``wandb`` package is installed."""
    return importlib.util.find_spec("wandb") is not None


def _wandb_logger(run_dir: Path) -> Any:
    if not wandb_available():
        raise ConfigError(WANDB_EXTRA)
    from torchrl.record.loggers.wandb import WandbLogger

    offline = os.environ.get("WANDB_MODE", "").strip().lower() in ("offline", "dryrun")
    run_dir = Path(run_dir)
    return WandbLogger(
        exp_name=run_dir.name, offline=offline, save_dir=str(run_dir),
        project=os.environ.get("WANDB_PROJECT") or "roska", log_env_packages=False,
    )


def flat_hparams(cfg: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """A nested config as ``{"ppo.lr": 3e-4, ...}`` of int, float, str and bool values.

    ``None`` becomes ``"None"`` and a list its JSON text (TensorBoard's hparams take scalars
    only).
    """
    out: dict[str, Any] = {}
    for k, v in cfg.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            if not v:
                out[key] = "{}"
            out.update(flat_hparams(v, f"{key}."))
        elif isinstance(v, bool | int | float | str):
            out[key] = v
        elif v is None:
            out[key] = "None"
        else:
            out[key] = json.dumps(v, default=str)
    return out


def log_hparams(logger: Any, cfg: Mapping[str, Any]) -> None:
    """Log ``cfg`` (nested) as the run's hyper-parameters: nested for W&B's run config,
    flattened (:func:`flat_hparams`) for CSV and TensorBoard."""
    if logger is None:
        return
    if isinstance(logger, TeeLogger):
        for lg in logger.loggers:
            log_hparams(lg, cfg)
        return
    logger.log_hparams(dict(cfg) if type(logger).__name__ == "WandbLogger" else flat_hparams(cfg))


def log_text(logger: Any, name: str, text: str, step: int | None = None) -> None:
    """Log a text (reward code): the logger's ``log_str`` if it has one (W&B), else its
    experiment's ``add_text`` (CSV: ``texts/<name><step>.txt``; TensorBoard: as a python code
    block)."""
    if logger is None:
        return
    if isinstance(logger, TeeLogger):
        for lg in logger.loggers:
            log_text(lg, name, text, step)
        return
    log_str = getattr(logger, "log_str", None)
    if callable(log_str):
        log_str(name, text, step=step)
        return
    add_text = getattr(getattr(logger, "experiment", None), "add_text", None)
    if not callable(add_text):
        return
    if type(logger).__name__ == "TensorboardLogger":  # markdown: keep the code's layout
        text = f"```python\n{text}\n```"
    add_text(name, text, global_step=step)


def close_logger(logger: Any) -> None:
    """Flush and close ``logger`` (``None``: nothing)."""
    close = getattr(logger, "close", None)
    if callable(close):
        close()
