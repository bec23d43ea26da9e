"""Entry point: ``python -m roska.main task=humanoid method=roska scale=small seed=3``.

``python -m roska.main resume=<run dir>`` continues an interrupted run in its own directory.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from roska.config import Config, ConfigError, register_configs, to_dataclass


def make_logger(cfg: Config, run_dir: Path) -> Any:
    """torchrl logger(s) writing under ``run_dir`` (``None`` for ``logger=none``)."""
    from roska.rl.loggers import make_logger_for

    return make_logger_for(cfg.logger, run_dir)


def run(cfg: Config, run_dir: Path) -> dict[str, Any]:
    """Run ``cfg`` with outputs under ``run_dir``; returns the summary."""
    from roska.envs import task_class

    task_class(cfg.task.name)  # an unknown task fails here, before anything runs
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(cfg)))
    s = cfg.scale
    if cfg.method.name in ("human", "sparse"):
        from roska.evolution.baselines import train_baseline

        with tqdm(total=s.epochs_eureka, desc=f"{cfg.task.name}/{cfg.method.name}",
                  unit="epoch", disable=not cfg.progress) as bar:
            return train_baseline(cfg, run_dir, make_logger(cfg, run_dir), bar).to_dict()
    from roska.evolution.executors import make_executor
    from roska.evolution.orchestrator import CoEvolution

    executor = make_executor(cfg.executor.kind, cfg.executor.workers, cfg.executor.address)
    try:
        with tqdm(total=s.rounds * s.samples, desc=f"{cfg.task.name}/{cfg.method.name}",
                  unit="cand", disable=not cfg.progress) as bar:
            return CoEvolution(cfg, run_dir, executor=executor, progress=bar).run()
    finally:
        executor.close()


def resolve(dcfg: DictConfig) -> tuple[Config, Path]:
    """The config and run directory: Hydra's, or the resumed run's own."""
    cfg = to_dataclass(dcfg)
    if cfg.resume is None:
        return cfg, Path(HydraConfig.get().runtime.output_dir)
    run_dir = Path(cfg.resume).expanduser().resolve()
    saved = run_dir / "config.yaml"
    if not saved.exists():
        raise ConfigError(f"resume: {saved} not found (not a roska run directory?)")
    merged = OmegaConf.merge(OmegaConf.structured(Config), OmegaConf.load(saved))
    old = to_dataclass(merged)
    old.resume = None
    return old, run_dir


@hydra.main(config_path="../conf", config_name="config", version_base="1.3")
def main(dcfg: DictConfig) -> float:
    cfg, run_dir = resolve(dcfg)
    summary = run(cfg, run_dir)
    tts = summary.get("tts_epochs", summary.get("epochs"))
    print(
        f"{summary['task']} {summary['method']} scale={summary['scale']} seed={summary['seed']}: "
        f"MTS = {summary['mts']:.4f} (TTS {tts} epochs) -> {run_dir}"
    )
    return float(summary["mts"])


register_configs()

if __name__ == "__main__":
    main()
