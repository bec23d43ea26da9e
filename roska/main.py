"""Entry point: ``python -m roska.main task=humanoid method=human scale=small seed=3``."""

from __future__ import annotations

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from roska.config import Config, register_configs, to_dataclass
from roska.evolution.baselines import RunSummary, train_baseline


def make_logger(cfg: Config, run_dir: Path):
    """torchrl logger(s) writing under ``run_dir`` (``None`` for ``logger=none``)."""
    from torchrl.record.loggers import CSVLogger, TensorboardLogger

    loggers = []
    if cfg.logger in ("csv", "both"):
        loggers.append(CSVLogger(exp_name="logs", log_dir=str(run_dir)))
    if cfg.logger in ("tensorboard", "both"):
        loggers.append(TensorboardLogger(exp_name="tb", log_dir=str(run_dir)))
    if not loggers:
        return None
    return loggers[0] if len(loggers) == 1 else _Tee(loggers)


class _Tee:
    """Fan one ``log_scalar`` call out to several torchrl loggers."""

    def __init__(self, loggers: list) -> None:
        self.loggers = loggers

    def log_scalar(self, name: str, value: float, step: int | None = None) -> None:
        for lg in self.loggers:
            lg.log_scalar(name, value, step=step)


def run(cfg: Config, run_dir: Path) -> RunSummary:
    """Run ``cfg`` with outputs under ``run_dir``."""
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(cfg)))
    logger = make_logger(cfg, run_dir)
    if cfg.method.name in ("human", "sparse"):
        with tqdm(
            total=cfg.scale.epochs_eureka, desc=f"{cfg.task.name}/{cfg.method.name}",
            unit="epoch", disable=not cfg.progress,
        ) as bar:
            return train_baseline(cfg, run_dir, logger=logger, progress=bar)
    raise NotImplementedError(f"method {cfg.method.name!r} is not implemented yet")


@hydra.main(config_path="../conf", config_name="config", version_base="1.3")
def main(dcfg: DictConfig) -> float:
    cfg = to_dataclass(dcfg)
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    summary = run(cfg, run_dir)
    print(
        f"{summary.task} {summary.method} scale={summary.scale} seed={summary.seed}: "
        f"MTS = {summary.mts:.4f} ({summary.epochs} epochs, {summary.frames} frames, "
        f"{summary.wall_s:.1f} s) -> {run_dir}"
    )
    return summary.mts


register_configs()

if __name__ == "__main__":
    main()
