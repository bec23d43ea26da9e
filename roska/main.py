"""Entry point: ``python -m roska.main task=humanoid method=roska scale=small seed=3``.

``python -m roska.main resume=<run dir>`` continues an interrupted run in its own directory.
Every method, baselines included, is a schedule (``conf/method/*.yaml``) run by the same
:class:`~roska.evolution.orchestrator.CoEvolution`; this module builds its components once
(task card, designer, executor, run-level logger) and injects them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from roska.config import Config, ConfigError, register_configs, to_dataclass
from roska.envs import task_card, task_class
from roska.evolution.executors import make_executor
from roska.evolution.orchestrator import CoEvolution
from roska.llm.factory import make_designer
from roska.records import Summary
from roska.rl.loggers import make_logger_for


def designer_for(cfg: Config, run_dir: Path) -> Any:
    """The reward designer of ``cfg.llm`` (``None`` for rows that never ask one)."""
    if cfg.method.rewards != "designer":
        return None
    return make_designer(cfg.llm, run_dir, seed=cfg.seed)


def run(cfg: Config, run_dir: Path) -> Summary:
    """Run ``cfg`` with outputs under ``run_dir``; returns the summary."""
    task_class(cfg.task.name)  # an unknown task fails here, before anything runs
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(OmegaConf.structured(cfg)))
    card = task_card(cfg.task.name, cfg.task.kwargs, cfg.task.description)
    designer = designer_for(cfg, run_dir)
    logger = make_logger_for(cfg.logger, run_dir)
    executor = make_executor(cfg.executor.kind, cfg.executor.workers, cfg.executor.address)
    total = cfg.method.num_rounds(cfg.scale) * cfg.method.num_samples(cfg.scale)
    try:
        with tqdm(total=total, desc=f"{cfg.task.name}/{cfg.method.name}", unit="cand",
                  disable=not cfg.progress) as bar:
            runner = CoEvolution(cfg, run_dir, designer=designer, executor=executor, card=card,
                                 logger=logger, progress=bar)
            return runner.run()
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
    s = run(cfg, run_dir)
    print(
        f"{s.task} {s.method} scale={s.scale} seed={s.seed}: "
        f"MTS = {s.mts:.4f} (TTS {s.tts_epochs} epochs) -> {run_dir}"
    )
    return float(s.mts)


register_configs()

if __name__ == "__main__":
    main()
