"""Parameter fusion of a trained policy with a fresh random initialisation (ROSKA Eq. 7).

At the start of each DP-round the policy that won the previous round, ``theta_best``, is blended
with a freshly drawn random initialisation ``theta_0``::

    theta_f(alpha) = alpha * theta_best + (1 - alpha) * theta_0,        0 <= alpha <= 1

``alpha = 1`` keeps the trained policy as it is (full inheritance, ROSKA-100%), ``alpha = 0``
restarts from scratch (ROSKA-0%); values in between keep part of the learned skill while giving
back some plasticity. The fusion ratio itself is chosen by :mod:`roska.evolution.search`.

Two levels are provided:

* :func:`fuse_state_dict` blends two ``nn.Module.state_dict()``-like mappings of tensors.
* :func:`fuse_policy_state` blends a trainer's state, a dict of sub-state-dicts such as
  ``{"actor": {...}, "critic": {...}, "obs_norm": {...}, "optim": {...}, "epoch": int}``: only the
  network parameters are fused, the rest is taken from ``best`` and the optimiser state is dropped.

Both functions are pure: they never modify their inputs and the returned tensors share no memory
with them.
"""

from __future__ import annotations

import copy
import math
import numbers
from collections.abc import Mapping, Sequence
from typing import Any

import torch
from torch import Tensor

__all__ = ["FusionError", "OPTIM_KEY", "fuse_policy_state", "fuse_state_dict"]

#: Key of the optimiser state in a trainer state dict; dropped by :func:`fuse_policy_state`.
OPTIM_KEY = "optim"

# Dtypes whose arithmetic is done in float32 and cast back, so that the blend of two half-precision
# tensors is rounded once rather than at every intermediate step.
_LOW_PRECISION = (torch.float16, torch.bfloat16)


class FusionError(ValueError):
    """Raised when two states cannot be fused (mismatched keys, shapes, dtypes or a bad alpha)."""


def _check_alpha(alpha: Any) -> float:
    """Returns ``alpha`` as a Python float, or raises FusionError if it is not a finite number in [0, 1]."""
    if isinstance(alpha, Tensor):
        if alpha.numel() != 1:
            raise FusionError(f"alpha must be a scalar, got a tensor of shape {tuple(alpha.shape)}")
        alpha = alpha.item()
    if isinstance(alpha, bool) or not isinstance(alpha, numbers.Real):
        raise FusionError(
            f"alpha must be a real number in [0, 1], got {alpha!r} ({type(alpha).__name__})"
        )
    value = float(alpha)
    if not math.isfinite(value) or not 0.0 <= value <= 1.0:
        raise FusionError(f"alpha must be a finite number in [0, 1], got {value!r}")
    return value


def _is_fusable(t: Tensor) -> bool:
    return t.is_floating_point() or t.is_complex()


def _fuse(
    best: Mapping[str, Tensor], init: Mapping[str, Tensor], alpha: float, prefix: str
) -> dict[str, Tensor]:
    """Fuses two flat state dicts; ``prefix`` is prepended to key names in error messages."""
    if not isinstance(best, Mapping) or not isinstance(init, Mapping):
        raise FusionError(
            f"{prefix or 'state'}: expected two mappings of tensors, got "
            f"{type(best).__name__} and {type(init).__name__}"
        )
    missing = [k for k in best if k not in init]
    extra = [k for k in init if k not in best]
    if missing or extra:
        parts = []
        if missing:
            parts.append(f"keys only in best: {[prefix + str(k) for k in missing]}")
        if extra:
            parts.append(f"keys only in init: {[prefix + str(k) for k in extra]}")
        raise FusionError("state dicts have different keys; " + "; ".join(parts))

    out: dict[str, Tensor] = {}
    with torch.no_grad():
        for key, b in best.items():
            i = init[key]
            name = prefix + str(key)
            if not isinstance(b, Tensor) or not isinstance(i, Tensor):
                raise FusionError(
                    f"{name!r}: expected tensors, got {type(b).__name__} (best) and "
                    f"{type(i).__name__} (init)"
                )
            if b.shape != i.shape:
                raise FusionError(
                    f"{name!r}: shape mismatch, best {tuple(b.shape)} vs init {tuple(i.shape)}"
                )
            if b.dtype != i.dtype:
                raise FusionError(f"{name!r}: dtype mismatch, best {b.dtype} vs init {i.dtype}")
            if b.device != i.device:
                raise FusionError(f"{name!r}: device mismatch, best {b.device} vs init {i.device}")
            b = b.detach()
            i = i.detach()
            if not _is_fusable(b):
                # Integer/bool buffers (e.g. BatchNorm's num_batches_tracked, step counters,
                # masks) are not parameters: blending them is meaningless, so take best's.
                out[key] = b.clone()
            elif alpha == 1.0:
                # The endpoints are special-cased because the floating-point formula is not
                # exact there: alpha*x + (1-alpha)*y at alpha=1 computes x + 0*y, which turns a
                # -0.0 in x into +0.0 and is NaN wherever y is inf or NaN (0*inf = NaN); for
                # half-precision inputs the float32 round trip could also differ. Copying
                # guarantees theta_f(1) == theta_best and theta_f(0) == theta_0 bit for bit, so
                # ROSKA-100% / ROSKA-0% really are "inherit as is" / "restart from scratch".
                out[key] = b.clone()
            elif alpha == 0.0:
                out[key] = i.clone()
            else:
                compute = torch.float32 if b.dtype in _LOW_PRECISION else b.dtype
                fused = alpha * b.to(compute) + (1.0 - alpha) * i.to(compute)
                out[key] = fused.to(b.dtype)
    return out


def fuse_state_dict(
    best: Mapping[str, Tensor], init: Mapping[str, Tensor], alpha: float
) -> dict[str, Tensor]:
    """Blends two state dicts with ratio ``alpha`` (ROSKA Eq. 7).

    For every floating-point (or complex) tensor the result is
    ``alpha * best[k] + (1 - alpha) * init[k]``, computed elementwise in the tensor's dtype
    (float32 for float16/bfloat16, then cast back). Non-floating tensors (integer counters, bool
    masks) are copied from ``best``. ``alpha == 1`` returns an exact copy of ``best`` and
    ``alpha == 0`` an exact copy of ``init`` (bitwise, see the comment in the code).

    Args:
        best (Mapping[str, Tensor]): state dict of the previous round's best policy,
            ``theta_best``. Each tensor may have any shape.
        init (Mapping[str, Tensor]): state dict of a fresh random initialisation ``theta_0`` of the
            same architecture: same keys, and for each key the same shape, dtype and device.
        alpha (float): fusion ratio, a finite number in [0, 1]; the weight of ``best``.

    Returns:
        dict[str, Tensor]: the fused state dict, with ``best``'s key order; for each key a new
        tensor of the same shape, dtype and device as the inputs (no memory shared with them,
        ``requires_grad=False``). The inputs are not modified.

    Raises:
        FusionError: if ``alpha`` is not a finite number in [0, 1], if the key sets differ, or if a
            key's values are not tensors or differ in shape, dtype or device. The message names the
            offending key(s).
    """
    return _fuse(best, init, _check_alpha(alpha), prefix="")


def fuse_policy_state(
    best: Mapping[str, Any],
    init: Mapping[str, Any],
    alpha: float,
    param_keys: Sequence[str] = ("actor", "critic"),
) -> dict[str, Any]:
    """Fuses a trainer's state: network parameters are blended, everything else comes from ``best``.

    A trainer state is a dict of sub-state-dicts, e.g.
    ``{"actor": {...}, "critic": {...}, "obs_norm": {...}, "optim": {...}, "epoch": int}``. Each
    entry named in ``param_keys`` is fused with :func:`fuse_state_dict`. Every other entry of
    ``best`` is deep-copied from ``best``: notably the observation normaliser's running mean/var/
    count, which are statistics of the observation distribution the inherited weights were trained
    on, not parameters, so blending them with a fresh normaliser's would mis-scale the inputs of
    the inherited weights. The optimiser state (key ``"optim"``) is dropped: Adam's moment estimates
    belong to ``theta_best``'s trajectory and do not describe the fused point, so a fresh optimiser
    is used after fusion; the caller must build it (loading the returned dict into a trainer must
    leave the optimiser freshly initialised). Entries present only in ``init`` are ignored.

    Args:
        best (Mapping[str, Any]): trainer state of the previous round's best policy.
        init (Mapping[str, Any]): trainer state of a freshly initialised trainer (same architecture).
        alpha (float): fusion ratio in [0, 1], the weight of ``best`` (see :func:`fuse_state_dict`).
        param_keys (Sequence[str]): the entries holding network parameters to fuse. Must not
            contain ``"optim"``.

    Returns:
        dict[str, Any]: the fused trainer state, in ``best``'s key order, without ``"optim"``. The
        inputs are not modified and nothing in the result aliases them.

    Raises:
        FusionError: if an entry of ``param_keys`` is missing from ``best`` or ``init``, or if the
            fusion of one of them fails (the message names the entry and the key, e.g.
            ``'actor.net.0.weight'``), or if ``alpha`` is invalid.
        TypeError: if ``param_keys`` is a single string rather than a sequence of strings.
    """
    if isinstance(param_keys, str):
        raise TypeError(f"param_keys must be a sequence of keys, not the string {param_keys!r}")
    param_keys = tuple(param_keys)
    if OPTIM_KEY in param_keys:
        raise FusionError(f"{OPTIM_KEY!r} holds optimiser state, it cannot be a param key")
    a = _check_alpha(alpha)
    for name, state in (("best", best), ("init", init)):
        if not isinstance(state, Mapping):
            raise FusionError(f"{name} must be a mapping, got {type(state).__name__}")
        missing = [k for k in param_keys if k not in state]
        if missing:
            raise FusionError(f"{name} is missing the param key(s) {missing}")

    out: dict[str, Any] = {}
    for key, value in best.items():
        if key == OPTIM_KEY:
            continue
        if key in param_keys:
            out[key] = _fuse(value, init[key], a, prefix=f"{key}.")
        else:
            out[key] = copy.deepcopy(value)
    return out
