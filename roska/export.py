"""Export a run's best policy as a standalone module: TorchScript, or ONNX.

Usage::

    python -m roska.export RUN_DIR --format torchscript|onnx --out FILE

The exported module maps raw observations ``[B, O]`` (float32) to actions ``[B, A]``: the
deterministic policy, ``clamp(mean(normalise(obs)), -1, 1)``, with the observation
normaliser's statistics folded in as float32 constants (``(obs - loc) / sqrt(var + eps)``,
clipped to ``+-clip`` as :class:`~roska.rl.transforms.RunningObsNorm` does). Loading it needs
neither roska nor torchrl::

    import torch
    extra = {"meta.json": ""}
    policy = torch.jit.load("policy.ts", _extra_files=extra)   # extra["meta.json"]: task, sizes
    action = policy(torch.randn(1, 60))

The ONNX file (``pip install 'roska[onnx]'``) has the input ``observation`` and the output
``action``, the batch dimension dynamic, and the same description in its metadata
(``roska_meta``); ``onnxruntime.InferenceSession(FILE)`` runs it.
"""

from __future__ import annotations

import argparse
import copy
import json
import logging
import os
import sys
import warnings
from pathlib import Path
from typing import Any

import torch
from torch import nn

from roska.rl.checkpoint import LoadedPolicy, PolicyLoadError, load_policy

FORMATS = ("torchscript", "onnx")
#: version of the exported description (``meta.json``)
EXPORT_FORMAT = 1


class ExportedPolicy(nn.Module):
    """``obs [B, O] -> action [B, A]``: normalise with constant statistics, mean, clamp.

    Args:
        mean_net: the network ``normalised obs -> action mean`` (copied).
        loc, var: the observation statistics ``[O]`` (``None``: no normalisation).
        eps, clip: the normaliser's variance floor and bound.
    """

    def __init__(self, mean_net: nn.Module, loc: torch.Tensor | None, var: torch.Tensor | None,
                 eps: float = 1e-8, clip: float = 5.0) -> None:
        super().__init__()
        self.mean_net = copy.deepcopy(mean_net).float().eval()
        for p in self.mean_net.parameters():
            p.requires_grad_(False)
        self.normalize = loc is not None
        if loc is None or var is None:
            loc, var = torch.zeros(1), torch.ones(1)
            eps = 0.0
        self.register_buffer("obs_loc", loc.double().float())
        self.register_buffer("obs_std", torch.sqrt(var.double() + eps).float())
        self.clip = float(clip)
        self.eval()

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        x = obs.to(torch.float32)
        if self.normalize:
            # buffers: nn.Module's stub types them Tensor | Module (TorchScript reads no casts)
            x = ((x - self.obs_loc) / self.obs_std).clamp(  # type: ignore[operator]
                -self.clip, self.clip)
        return self.mean_net(x).clamp(-1.0, 1.0)


def exported_module(policy: LoadedPolicy) -> ExportedPolicy:
    """The :class:`ExportedPolicy` of a loaded policy."""
    net = policy.actor.net  # GaussianPolicyNet: .mlp is obs -> mean
    norm = policy.obs_norm
    if norm is None:
        return ExportedPolicy(net.mlp, None, None)
    return ExportedPolicy(net.mlp, norm.loc, norm.var, norm.eps, norm.clip)


def export_meta(policy: LoadedPolicy, fmt: str) -> dict[str, Any]:
    """The description stored with an export (plain data)."""
    m = policy.meta
    return {
        "export_format": EXPORT_FORMAT,
        "format": fmt,
        "task": m["task"],
        "task_kwargs": m.get("task_kwargs", {}),
        "observation_dim": int(m["observation_dim"]),
        "action_dim": int(m["action_dim"]),
        "input": "observation [B, observation_dim] float32, raw (not normalised)",
        "output": "action [B, action_dim] float32 in [-1, 1] (deterministic: the mean)",
        "obs_norm": policy.obs_norm is not None,
        "roska_version": m.get("roska_version", "unknown"),
        "policy_format": m.get("format"),
        "checkpoint": str(policy.path),
    }


def export_torchscript(policy: LoadedPolicy, out: str | os.PathLike) -> Path:
    """Script the policy and save it to ``out`` with ``meta.json`` as an extra file."""
    out = Path(out)
    module = torch.jit.script(exported_module(policy))
    meta = json.dumps(export_meta(policy, "torchscript"), indent=1)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    torch.jit.save(module, str(tmp), _extra_files={"meta.json": meta})
    os.replace(tmp, out)
    return out


def onnx_available() -> str:
    """``""`` when ONNX export works here, else why not (with the fix)."""
    for name in ("onnx", "onnxscript"):
        try:
            __import__(name)
        except ImportError:
            return f"ONNX export needs {name}: pip install 'roska[onnx]'"
    return ""


def export_onnx(policy: LoadedPolicy, out: str | os.PathLike) -> Path:
    """Export the policy to ONNX (dynamic batch) with the description in its metadata."""
    why = onnx_available()
    if why:
        raise RuntimeError(why)
    import onnx

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    module = exported_module(policy)
    example = torch.zeros(2, policy.observation_dim)
    tmp = out.with_name(out.name + ".tmp")
    batch = torch.export.Dim("batch", min=1)
    log = logging.getLogger("torch.onnx")
    level = log.level
    log.setLevel(logging.ERROR)  # "torchvision is not installed. Skipping torchvision::nms"...
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            torch.onnx.export(
                module, (example,), str(tmp), input_names=["observation"],
                output_names=["action"], dynamic_shapes={"obs": {0: batch}},
                external_data=False, verbose=False,
            )
    finally:
        log.setLevel(level)
    model = onnx.load(str(tmp))
    entry = model.metadata_props.add()
    entry.key, entry.value = "roska_meta", json.dumps(export_meta(policy, "onnx"))
    onnx.save(model, str(tmp))
    os.replace(tmp, out)
    return out


def export(run: str | os.PathLike, fmt: str, out: str | os.PathLike) -> Path:
    """Load ``run``'s policy and export it as ``fmt`` to ``out``."""
    if fmt not in FORMATS:
        raise ValueError(f"--format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    policy = load_policy(run)
    if fmt == "torchscript":
        return export_torchscript(policy, out)
    return export_onnx(policy, out)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m roska.export",
        description="Export a run's best policy (deterministic actions, observation "
        "normalisation folded in) as TorchScript or ONNX, loadable without roska.",
    )
    p.add_argument("run", help="a run directory (its best/policy.pt) or a policy file")
    p.add_argument("--format", choices=FORMATS, default="torchscript")
    p.add_argument("--out", required=True, help="the file to write")
    args = p.parse_args(argv)
    try:
        path = export(args.run, args.format, args.out)
    except (PolicyLoadError, RuntimeError, ValueError) as err:
        print(f"roska.export: {err}", file=sys.stderr)
        return 2
    print(f"{args.format}: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
