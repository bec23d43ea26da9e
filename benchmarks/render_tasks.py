"""Save one rendered frame per task (single-copy ``rgb_array`` env) as a PNG, to look at them.

Usage::

    python benchmarks/render_tasks.py [--out benchmarks/out] [--tasks shadow_hand ...]
        [--steps 10] [--width 640 --height 480]

Each task is built with ``gymnasium.make(id, render_mode="rgb_array")``, reset with seed 0 and
stepped ``--steps`` times with zero actions (so hands hold their start pose and the cube has
settled), then rendered. Rendering is off-screen: the script sets ``MUJOCO_GL=egl`` unless the
environment already chooses a backend.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

MANIPULATION = ["shadow_hand", "shadow_hand_upside_down", "allegro_hand", "franka_cabinet"]


def render_task(task: str, out_dir: Path, steps: int = 10, width: int = 640, height: int = 480) -> Path:
    """Render ``task`` after ``steps`` zero-action steps and save ``<out_dir>/<task>.png``.

    Args:
        task: a registered roska task name.
        out_dir: folder for the PNG (created if missing).
        steps: zero-action env steps before the frame.
        width, height: image size in pixels.

    Returns:
        The PNG's path.
    """
    import gymnasium
    import numpy as np
    from PIL import Image

    from roska.envs import GYM_IDS

    env = gymnasium.make(GYM_IDS[task], render_mode="rgb_array", width=width, height=height)
    try:
        env.reset(seed=0)
        zero = np.zeros(env.action_space.shape, dtype=np.float32)
        for _ in range(steps):
            env.step(zero)
        frame = env.render()
    finally:
        env.close()
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{task}.png"
    Image.fromarray(frame).save(path)
    return path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "out")
    parser.add_argument("--tasks", nargs="+", default=MANIPULATION)
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    args = parser.parse_args()
    for task in args.tasks:
        path = render_task(task, args.out, args.steps, args.width, args.height)
        print(f"{task}: {path}")


if __name__ == "__main__":
    os.environ.setdefault("MUJOCO_GL", "egl")
    main()
