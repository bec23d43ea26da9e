"""Torch's process-global state: a clean start for every job, a check after every reward call.

A worker process trains job after job, so anything one job leaves in torch's global state
(grad mode, inference mode, anomaly detection, the deterministic-algorithms flag, the default
dtype, the RNG) would be the next job's starting point, and its failure would be recorded as
the next candidate's fault. The intra-op thread count is set per block by :func:`torch_threads`. :func:`clean_torch_state` gives each job the defaults and puts them
back after it; :class:`RewardStateGuard` tells, after a reward call, whether the call changed
the part of that state a reward could reach (grad mode, the default dtype).
"""

from __future__ import annotations

import contextlib
import dataclasses
from collections.abc import Iterator

import torch


@dataclasses.dataclass(frozen=True)
class TorchGlobals:
    """The global torch flags a job depends on.

    Attributes:
        grad: grad mode (``torch.is_grad_enabled``).
        inference: inference mode (``torch.is_inference_mode_enabled``).
        anomaly: anomaly detection (``torch.is_anomaly_enabled``).
        deterministic: ``torch.are_deterministic_algorithms_enabled``.
        dtype: the default floating dtype (``torch.get_default_dtype``).
    """

    grad: bool = True
    inference: bool = False
    anomaly: bool = False
    deterministic: bool = False
    dtype: torch.dtype = torch.float32

    @classmethod
    def now(cls) -> TorchGlobals:
        """The flags as they are in this thread now."""
        return cls(
            grad=torch.is_grad_enabled(),
            inference=torch.is_inference_mode_enabled(),
            anomaly=torch.is_anomaly_enabled(),
            deterministic=torch.are_deterministic_algorithms_enabled(),
            dtype=torch.get_default_dtype(),
        )


#: a fresh process's flags
DEFAULTS = TorchGlobals()


def _set_defaults() -> None:
    torch.set_grad_enabled(DEFAULTS.grad)
    torch.autograd.set_detect_anomaly(DEFAULTS.anomaly)
    torch.use_deterministic_algorithms(DEFAULTS.deterministic)
    torch.set_default_dtype(DEFAULTS.dtype)


@contextlib.contextmanager
def clean_torch_state(seed: int | None = None) -> Iterator[None]:
    """Run the block with torch's global flags at :data:`DEFAULTS`, and restore them after.

    Inference mode cannot be switched off globally; the block runs inside
    ``torch.inference_mode(False)``, which is the same for everything in it. The thread count is
    set by the caller (:func:`roska.rl.trainer.torch_threads`); the RNG is seeded with ``seed``
    when given (the trainer seeds it again from the job's seed).
    """
    try:
        with torch.inference_mode(False):
            _set_defaults()
            if seed is not None:
                torch.manual_seed(seed)
            yield
    finally:  # after the inference-mode guard, which restores the grad mode it found
        _set_defaults()


@contextlib.contextmanager
def torch_threads(n: int | None) -> Iterator[None]:
    """Run the block with ``n`` intra-op torch threads, then restore the count it found.

    ``None`` or ``n <= 0``: leave the count as it is (a job's ``torch_threads=0``, a search
    without a thread setting).
    """
    old = torch.get_num_threads()
    if n is not None and n > 0:
        torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(old)


class RewardStateGuard:
    """Whether a reward call left grad mode and the default dtype as it found them.

    Use: ``guard = RewardStateGuard()`` before the call, ``guard.changed()`` after it: a
    description of what changed (and the change undone), or ``""``. Two C calls each way, so
    cheap enough for every env step.
    """

    def __init__(self) -> None:
        self.grad = torch.is_grad_enabled()
        self.dtype = torch.get_default_dtype()

    def changed(self) -> str:
        """What the call changed, undone; ``""`` when nothing."""
        what = []
        if torch.is_grad_enabled() != self.grad:
            what.append(f"grad mode ({self.grad} -> {torch.is_grad_enabled()})")
            torch.set_grad_enabled(self.grad)
        if torch.get_default_dtype() != self.dtype:
            what.append(f"the default dtype ({self.dtype} -> {torch.get_default_dtype()})")
            torch.set_default_dtype(self.dtype)
        return " and ".join(what)


__all__ = ["DEFAULTS", "RewardStateGuard", "TorchGlobals", "clean_torch_state", "torch_threads"]
