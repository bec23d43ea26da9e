"""torchrl loggers for training records (CSV and/or TensorBoard under a run directory)."""

from __future__ import annotations

from pathlib import Path
from typing import Any


class TeeLogger:
    """Fans one ``log_scalar`` call out to several torchrl loggers."""

    def __init__(self, loggers: list) -> None:
        self.loggers = loggers

    def log_scalar(self, name: str, value: float, step: int | None = None) -> None:
        for lg in self.loggers:
            lg.log_scalar(name, value, step=step)


def make_logger_for(kind: str, run_dir: Path) -> Any:
    """``csv`` | ``tensorboard`` | ``both`` | ``none`` torchrl logger(s) under ``run_dir``."""
    if kind == "none":
        return None
    from torchrl.record.loggers import CSVLogger, TensorboardLogger

    loggers = []
    if kind in ("csv", "both"):
        loggers.append(CSVLogger(exp_name="logs", log_dir=str(run_dir)))
    if kind in ("tensorboard", "both"):
        loggers.append(TensorboardLogger(exp_name="tb", log_dir=str(run_dir)))
    if not loggers:
        raise ValueError(f"logger must be csv, tensorboard, both or none, got {kind!r}")
    return loggers[0] if len(loggers) == 1 else TeeLogger(loggers)
