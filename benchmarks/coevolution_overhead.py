"""Co-evolution overhead: a whole roska run's wall time over the PPO time its frames need.

Runs ``python -m roska.main task=<task> method=roska scale=<scale> [overrides]`` in a fresh
process (start-up, imports, the designer, reward checks and compiles, SC-BO fits, fusion,
record writing, held-out evaluation: everything), timed from outside, then reads the run's
records:

  tts_frames        the run's total training frames (``summary.json``)
  ppo_frames_per_s  PPO's own speed in the same run: frames over (collect_s + update_s) of
                    every epoch record its jobs wrote (``jobs/*/result.json``)
  ppo_s             tts_frames / ppo_frames_per_s: what the frames cost at PPO's speed
  overhead ratio    wall_s / ppo_s (1.0: nothing but PPO)

Usage::

    python benchmarks/coevolution_overhead.py [--task ant] [--scale small] \
        [--override scale.rounds=2 --override scale.samples=3] [--keep DIR]

Prints a table and one JSON line (``ratios.wall_vs_ppo``).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def ppo_speed(run_dir: Path, frames_per_epoch: int) -> tuple[float, float, int]:
    """(frames, PPO seconds, epochs) over every epoch record of the run's jobs."""
    seconds = 0.0
    epochs = 0
    for result in sorted(run_dir.glob("jobs/*/result.json")):
        for r in json.loads(result.read_text()).get("records", []):
            seconds += r["collect_s"] + r["update_s"]
            epochs += 1
    return epochs * frames_per_epoch, seconds, epochs


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--task", default="ant")
    p.add_argument("--scale", default="small")
    p.add_argument("--override", action="append", default=[], help="extra Hydra overrides")
    p.add_argument("--keep", default="", help="run directory to keep (default: a temporary one)")
    args = p.parse_args()
    root = Path(__file__).resolve().parents[1]
    run_dir = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="roska_overhead_"))
    if run_dir.exists() and any(run_dir.iterdir()):
        sys.exit(f"{run_dir} is not empty")
    cmd = [
        sys.executable, "-m", "roska.main", f"task={args.task}", "method=roska",
        f"scale={args.scale}", *args.override, f"hydra.run.dir={run_dir}", "progress=false",
    ]
    env = dict(os.environ, LITELLM_LOCAL_MODEL_COST_MAP="True")
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=root, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.exit(f"run failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    summary = json.loads((run_dir / "summary.json").read_text())
    frames, seconds, epochs = ppo_speed(run_dir, summary["frames_per_epoch"])
    fps = frames / seconds
    tts_frames = summary["tts_frames"]
    ppo_s = tts_frames / fps
    res = {
        "command": " ".join(cmd[1:]),
        "wall_s": wall,
        "in_process_s": summary.get("wall_s"),
        "tts_frames": tts_frames,
        "tts_epochs": summary["tts_epochs"],
        "ppo_frames_per_s": fps,
        "ppo_epochs_measured": epochs,
        "ppo_s": ppo_s,
        "mts": summary["mts"],
    }
    ratios = {"wall_vs_ppo": wall / ppo_s}
    print(f"# co-evolution overhead, {args.task} roska scale={args.scale} {' '.join(args.override)}; "
          f"{platform.machine()}, {os.cpu_count()} cores")
    for k in ("wall_s", "in_process_s", "tts_frames", "ppo_frames_per_s", "ppo_s"):
        print(f"{k:20s}{res[k]:>14,.1f}")
    print(f"{'wall / ppo':20s}{ratios['wall_vs_ppo']:>14.3f}  (target <= 1.10)")
    print(json.dumps({"benchmark": "coevolution_overhead", "results": res, "ratios": ratios}))
    if not args.keep:
        shutil.rmtree(run_dir, ignore_errors=True)


if __name__ == "__main__":
    main()
