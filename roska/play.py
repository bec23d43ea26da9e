"""Play a run's best policy: score it like the held-out evaluation, optionally record a video.

Usage::

    MUJOCO_GL=egl python -m roska.play RUN_DIR [--episodes 8] [--seed 0] [--num-envs K]
        [--video out.mp4] [--fps FPS] [--width 640 --height 480]

``RUN_DIR`` is a run directory (its ``best/policy.pt``) or a policy file
(:mod:`roska.rl.checkpoint`). The policy acts deterministically (its action mean) and is scored
by :func:`roska.rl.evaluate.evaluate_policy`, the code of the held-out evaluation that ends
every run: round ``r`` of ``K`` copies resets them with env seed ``2**31 + seed + r``, seeds no
training job uses; each copy's first complete episode counts. With the run's own seed, as many
episodes and ``--num-envs`` as its evaluation (``eval.num_envs``, at most the episodes), the
score is the one in ``best/eval.json``.

``--video`` records copy 0's episode of every round (all episodes with ``--num-envs 1``)
off-screen with ``mujoco.Renderer`` into an MP4 (H.264, imageio + imageio-ffmpeg: ``pip install
'roska[video]'``). Off-screen rendering needs ``MUJOCO_GL=egl`` (or ``osmesa``) on a machine
without a display.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path
from typing import Any

import torch
from tqdm import tqdm

from roska.envs.base import BatchedTask
from roska.rl.checkpoint import LoadedPolicy, PolicyLoadError, load_policy
from roska.rl.evaluate import EVAL_SEED_OFFSET, Evaluation, evaluate_policy


class VideoError(RuntimeError):
    """A video cannot be recorded (no MP4 writer, no off-screen OpenGL)."""


def mp4_writer_available() -> str:
    """``""`` when an MP4 writer is available, else why not (with the fix)."""
    try:
        import imageio.v2  # noqa: F401
        import imageio_ffmpeg
    except ImportError as err:
        return f"no MP4 writer ({err.name} is not installed): pip install 'roska[video]'"
    try:
        imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError as err:
        return f"imageio-ffmpeg finds no ffmpeg executable ({err})"
    return ""


def _free_camera(task: BatchedTask, data: Any) -> Any:
    """The view :class:`~roska.envs.gym_api.SingleTaskEnv` renders without a named camera."""
    import mujoco

    cam = mujoco.MjvCamera()
    mujoco.mjv_defaultFreeCamera(task.model, cam)
    if task.model.nbody > 1:
        cam.lookat[:] = data.xpos[1]
    cam.distance = getattr(task, "render_distance", 4.0)
    cam.elevation = -20.0
    cam.azimuth = 135.0
    return cam


class VideoRecorder:
    """Renders copy 0 of a task into an MP4, frame by frame (``on_step`` of the evaluation).

    Args:
        task: the task being evaluated.
        path: the MP4 to write.
        fps: frames per second of the video.
        width, height: frame size in pixels (multiples of 16 keep it exact).
    """

    def __init__(self, task: BatchedTask, path: str | os.PathLike, fps: float,
                 width: int, height: int) -> None:
        why = mp4_writer_available()
        if why:
            raise VideoError(why)
        import imageio.v2 as imageio
        import mujoco

        self.task, self.path = task, Path(path)
        vis = task.model.vis.global_
        vis.offwidth, vis.offheight = max(vis.offwidth, width), max(vis.offheight, height)
        try:
            self.renderer = mujoco.Renderer(task.model, height, width)
        except Exception as err:
            gl = os.environ.get("MUJOCO_GL")
            hint = ("set MUJOCO_GL=egl (or MUJOCO_GL=osmesa) for off-screen rendering"
                    if not gl else f"MUJOCO_GL={gl} did not work here; try egl or osmesa")
            raise VideoError(f"cannot render off-screen ({err}): {hint}") from err
        self.camera = getattr(task, "render_camera", None)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.writer = imageio.get_writer(
            self.path, format="FFMPEG", mode="I", fps=fps, codec="libx264",
            pixelformat="yuv420p", macro_block_size=16, ffmpeg_log_level="error",
        )
        self.frames = 0
        self.episodes: set[int] = set()

    def __call__(self, round_: int, live: torch.Tensor) -> None:
        if not bool(live[0]):
            return
        data = self.task.get_data(0)
        cam = self.camera if self.camera is not None else _free_camera(self.task, data)
        self.renderer.update_scene(data, camera=cam)
        self.writer.append_data(self.renderer.render())
        self.frames += 1
        self.episodes.add(round_)

    def close(self) -> None:
        self.writer.close()
        self.renderer.close()


class _Progress:
    """A progress bar over the evaluation's rounds (stderr; only on a terminal), steps as its
    postfix: ``play`` is otherwise silent for seconds, ``--video`` for minutes."""

    def __init__(self, rounds: int, desc: str, then: Any = None) -> None:
        self.bar = tqdm(total=rounds, unit="round", desc=desc, disable=None, leave=False)
        self.then, self.round, self.steps = then, 0, 0

    def __call__(self, round_: int, live: torch.Tensor) -> None:
        if round_ > self.round:
            self.bar.update(round_ - self.round)
            self.round = round_
        self.steps += 1
        if self.steps % 50 == 0:
            self.bar.set_postfix(steps=self.steps, refresh=False)
        if self.then is not None:
            self.then(round_, live)

    def close(self) -> None:
        self.bar.update(self.bar.total - self.round)
        self.bar.close()


def play(
    policy: LoadedPolicy,
    episodes: int = 8,
    seed: int = 0,
    num_envs: int | None = None,
    video: str | os.PathLike | None = None,
    fps: float | None = None,
    width: int = 640,
    height: int = 480,
    nthread: int = 1,
) -> tuple[Evaluation, dict[str, Any]]:
    """Evaluate ``policy`` for ``episodes`` episodes (and record ``video``).

    Returns:
        The :class:`~roska.rl.evaluate.Evaluation` and the JSON-able report :func:`main`
        prints.
    """
    if episodes < 1:
        raise ValueError(f"--episodes must be >= 1, got {episodes}")
    k = min(episodes, 16) if num_envs is None else int(num_envs)
    if k < 1:
        raise ValueError(f"--num-envs must be >= 1, got {k}")
    task = policy.make_task(k, seed=None, nthread=nthread)
    recorder = None
    rounds = math.ceil(episodes / k)
    try:
        if video is not None:
            rate = fps if fps is not None else round(1.0 / task.dt)
            recorder = VideoRecorder(task, video, rate, width, height)
        progress = _Progress(rounds, "recording" if recorder else "playing", then=recorder)
        try:
            ev = evaluate_policy(policy.state, task, policy.ppo, episodes, seed, on_step=progress,
                                 obs_norm=policy.obs_norm_settings)
        finally:
            progress.close()
    finally:
        if recorder is not None:
            recorder.close()
        task.close()
    report: dict[str, Any] = {
        "task": policy.task_name,
        "checkpoint": str(policy.path),
        "episodes": ev.episodes,
        "score": ev.score,
        "ci95": [x if math.isfinite(x) else None for x in ev.ci95],
        "episode_scores": ev.episode_scores,
        "seed": seed,
        "num_envs": k,
        "env_seeds": [EVAL_SEED_OFFSET + seed + r for r in range(rounds)],
    }
    if recorder is not None:
        report["video"] = {
            "path": str(recorder.path),
            "frames": recorder.frames,
            "fps": rate,
            # episode i of round r is the score at index r * num_envs + i
            "episodes": [r * k for r in sorted(recorder.episodes) if r * k < ev.episodes],
        }
    return ev, report


def score_line(ev: Evaluation) -> str:
    """``task score: mean ± half-width (95% CI [lo, hi], n episodes)``."""
    lo, hi = ev.ci95
    n = f"{ev.episodes} episode{'s' if ev.episodes != 1 else ''}"
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return f"task score: {ev.score:.4f} (no CI from {n})"
    return f"task score: {ev.score:.4f} ± {(hi - lo) / 2:.4f} (95% CI [{lo:.4f}, {hi:.4f}], {n})"


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m roska.play",
        description="Score a run's best policy with deterministic actions on fresh env seeds "
        "(the held-out evaluation's code) and optionally record it as an MP4.",
    )
    p.add_argument("run", help="a run directory (its best/policy.pt) or a policy file")
    p.add_argument("--episodes", type=int, default=8, help="episodes to score (default 8)")
    p.add_argument(
        "--seed", type=int, default=0,
        help="evaluation seed: round r resets with env seed 2**31 + SEED + r, apart from every "
        "training seed (< 2**31); a run's own held-out evaluation used the run's seed (default 0)",
    )
    p.add_argument("--num-envs", type=int, default=None,
                   help="copies side by side, one episode each per round (default "
                   "min(episodes, 16); the policy loads with any number)")
    p.add_argument("--video", default=None, metavar="OUT.mp4",
                   help="record copy 0's episode of each round (every episode with --num-envs "
                   "1); needs MUJOCO_GL=egl or osmesa without a display, and roska[video]")
    p.add_argument("--fps", type=float, default=None,
                   help="video frame rate (default: real time, 1 / the task's step)")
    p.add_argument("--width", type=int, default=640, help="video width (default 640)")
    p.add_argument("--height", type=int, default=480, help="video height (default 480)")
    p.add_argument("--threads", type=int, default=1, help="MuJoCo threads (default 1)")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    if args.video is not None:
        why = mp4_writer_available()
        if why:
            print(f"roska.play: cannot record {args.video}: {why}", file=sys.stderr)
            return 2
        if not os.environ.get("MUJOCO_GL") and not os.environ.get("DISPLAY"):
            print("roska.play: no display: set MUJOCO_GL=egl (or osmesa) to record off-screen, "
                  f"e.g. MUJOCO_GL=egl python -m roska.play {args.run} --video {args.video}",
                  file=sys.stderr)
            return 2
    try:
        policy = load_policy(args.run)
        ev, report = play(policy, args.episodes, args.seed, args.num_envs, args.video,
                          args.fps, args.width, args.height, args.threads)
    except (PolicyLoadError, VideoError, ValueError) as err:
        print(f"roska.play: {err}", file=sys.stderr)
        return 2
    print(score_line(ev))
    if "video" in report:
        v = report["video"]
        print(f"video: {v['path']} ({v['frames']} frames at {v['fps']:g} fps, "
              f"episodes {v['episodes']})")
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    sys.exit(main())
