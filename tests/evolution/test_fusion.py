"""Tests of roska.evolution.fusion (ROSKA Eq. 7)."""

import copy
import math

import numpy as np
import pytest
import torch
from torch import nn

from roska.evolution.fusion import FusionError, fuse_policy_state, fuse_state_dict


def _best():
    # An nn.Linear(2, 2) state dict plus two non-float buffers, with values set by hand.
    return {
        "weight": torch.tensor([[1.0, 2.0], [3.0, 4.0]]),
        "bias": torch.tensor([0.5, -1.0]),
        "count": torch.tensor(7, dtype=torch.int64),
        "mask": torch.tensor([True, False]),
    }


def _init():
    return {
        "weight": torch.tensor([[-1.0, 0.0], [2.0, -4.0]]),
        "bias": torch.tensor([1.5, 1.0]),
        "count": torch.tensor(3, dtype=torch.int64),
        "mask": torch.tensor([False, True]),
    }


def test_hand_computed_quarter():
    out = fuse_state_dict(_best(), _init(), 0.25)
    # weight: 0.25*[[1,2],[3,4]] + 0.75*[[-1,0],[2,-4]] (all dyadic: exact in float32)
    assert torch.equal(out["weight"], torch.tensor([[-0.5, 0.5], [2.25, -2.0]]))
    # bias: 0.25*[0.5,-1] + 0.75*[1.5,1] = [0.125+1.125, -0.25+0.75]
    assert torch.equal(out["bias"], torch.tensor([1.25, 0.5]))
    # non-float buffers come from best
    assert torch.equal(out["count"], torch.tensor(7))
    assert out["count"].dtype == torch.int64
    assert torch.equal(out["mask"], torch.tensor([True, False]))
    assert list(out) == ["weight", "bias", "count", "mask"]


def test_hand_computed_point_three():
    out = fuse_state_dict(_best(), _init(), 0.3)
    torch.testing.assert_close(out["weight"], torch.tensor([[-0.4, 0.6], [2.3, -1.6]]))
    torch.testing.assert_close(out["bias"], torch.tensor([1.2, 0.4]))
    assert out["weight"].dtype == torch.float32


def test_fused_state_loads_into_linear():
    best, init = nn.Linear(2, 2), nn.Linear(2, 2)
    with torch.no_grad():
        best.weight.copy_(torch.tensor([[1.0, 2.0], [3.0, 4.0]]))
        best.bias.copy_(torch.tensor([0.5, -1.0]))
        init.weight.copy_(torch.tensor([[-1.0, 0.0], [2.0, -4.0]]))
        init.bias.copy_(torch.tensor([1.5, 1.0]))
    net = nn.Linear(2, 2)
    net.load_state_dict(fuse_state_dict(best.state_dict(), init.state_dict(), 0.25))
    # x = [1, 1]: W x + b = [-0.5+0.5+1.25, 2.25-2.0+0.5]
    y = net(torch.tensor([1.0, 1.0]))
    assert torch.equal(y.detach(), torch.tensor([1.25, 0.75]))


@pytest.mark.parametrize("dtype", [torch.float32, torch.float64, torch.float16, torch.bfloat16])
def test_endpoints_exact(dtype):
    g = torch.Generator().manual_seed(0)
    best = {"w": torch.randn(5, 7, generator=g).to(dtype), "n": torch.tensor(4)}
    init = {"w": torch.randn(5, 7, generator=g).to(dtype), "n": torch.tensor(9)}
    one = fuse_state_dict(best, init, 1.0)
    zero = fuse_state_dict(best, init, 0)
    assert torch.equal(one["w"], best["w"]) and one["w"].dtype == dtype
    assert torch.equal(zero["w"], init["w"]) and zero["w"].dtype == dtype
    assert torch.equal(zero["n"], best["n"])  # counters always from best
    mid = fuse_state_dict(best, init, 0.5)["w"]
    assert mid.dtype == dtype
    # one rounding: the exact mean, rounded to dtype
    assert torch.equal(mid, ((best["w"].double() + init["w"].double()) / 2).to(dtype))


def test_endpoints_exact_where_the_formula_is_not():
    # -0.0 in best and inf/nan in init: the plain formula gives +0.0 and NaN at alpha=1.
    best = {"w": torch.tensor([-0.0, 1.0, 2.0])}
    init = {"w": torch.tensor([0.0, math.inf, math.nan])}
    naive = 1.0 * best["w"] + 0.0 * init["w"]
    assert not naive[0].signbit() and naive[1:].isnan().all()
    out = fuse_state_dict(best, init, 1.0)["w"]
    assert torch.equal(out, best["w"])
    assert torch.equal(out.signbit(), best["w"].signbit())
    assert torch.equal(fuse_state_dict(init, best, 0.0)["w"].signbit(), best["w"].signbit())


def test_no_aliasing_and_inputs_untouched():
    best, init = _best(), _init()
    before = copy.deepcopy((best, init))
    for alpha in (0.0, 0.25, 1.0):
        out = fuse_state_dict(best, init, alpha)
        for k, v in out.items():
            assert v.data_ptr() not in (best[k].data_ptr(), init[k].data_ptr())
            v.zero_()
    for k in best:
        assert torch.equal(best[k], before[0][k]) and torch.equal(init[k], before[1][k])


def test_requires_grad_parameters_are_detached():
    best = dict(nn.Linear(2, 2).named_parameters())
    init = dict(nn.Linear(2, 2).named_parameters())
    out = fuse_state_dict(best, init, 0.5)
    assert not any(v.requires_grad for v in out.values())


@pytest.mark.parametrize("alpha", [np.float32(0.25), np.float64(0.25), torch.tensor(0.25)])
def test_alpha_number_types(alpha):
    out = fuse_state_dict(_best(), _init(), alpha)
    assert torch.equal(out["bias"], torch.tensor([1.25, 0.5]))


@pytest.mark.parametrize("alpha", [-0.1, 1.0001, math.nan, math.inf, -math.inf, "0.5", None, True])
def test_bad_alpha(alpha):
    with pytest.raises(FusionError, match="alpha"):
        fuse_state_dict(_best(), _init(), alpha)


def test_missing_and_extra_keys_named():
    init = _init()
    del init["bias"]
    with pytest.raises(FusionError, match="bias"):
        fuse_state_dict(_best(), init, 0.5)
    init = _init()
    init["extra.weight"] = torch.zeros(1)
    with pytest.raises(FusionError, match=r"extra\.weight"):
        fuse_state_dict(_best(), init, 0.5)


def test_shape_mismatch_named():
    init = _init()
    init["weight"] = torch.zeros(2, 3)
    with pytest.raises(FusionError, match=r"'weight'.*shape"):
        fuse_state_dict(_best(), init, 0.5)


def test_dtype_mismatch_named():
    init = _init()
    init["bias"] = init["bias"].double()
    with pytest.raises(FusionError, match=r"'bias'.*dtype"):
        fuse_state_dict(_best(), init, 0.5)
    init = _init()
    init["count"] = init["count"].int()  # non-float buffers are checked too
    with pytest.raises(FusionError, match=r"'count'.*dtype"):
        fuse_state_dict(_best(), init, 0.5)


def test_non_tensor_value_named():
    init = _init()
    init["bias"] = [1.5, 1.0]
    with pytest.raises(FusionError, match="'bias'"):
        fuse_state_dict(_best(), init, 0.5)


# --------------------------------------------------------------------------------------------
# fuse_policy_state
# --------------------------------------------------------------------------------------------


def _trainer_state(scale: float, mean: float, epoch: int):
    return {
        "actor": {
            "net.0.weight": torch.full((3, 2), scale),
            "net.0.bias": torch.full((3,), -scale),
            "log_std": torch.tensor([scale]),
        },
        "critic": {"net.0.weight": torch.full((1, 3), 2 * scale), "steps": torch.tensor(epoch)},
        "obs_norm": {
            "mean": torch.full((2,), mean),
            "var": torch.full((2,), 2 * mean),
            "count": torch.tensor(100.0 * epoch),
        },
        "optim": {"state": {0: {"exp_avg": torch.ones(3)}}, "param_groups": [{"lr": 3e-4}]},
        "epoch": epoch,
    }


def test_policy_state_fusion():
    best, init = _trainer_state(1.0, 5.0, 40), _trainer_state(-3.0, 0.0, 0)
    out = fuse_policy_state(best, init, 0.25)
    assert list(out) == ["actor", "critic", "obs_norm", "epoch"]  # optim dropped
    # actor: 0.25*1 + 0.75*(-3) = -2, bias 0.25*(-1) + 0.75*3 = 2
    assert torch.equal(out["actor"]["net.0.weight"], torch.full((3, 2), -2.0))
    assert torch.equal(out["actor"]["net.0.bias"], torch.full((3,), 2.0))
    assert torch.equal(out["actor"]["log_std"], torch.tensor([-2.0]))
    # critic: 0.25*2 + 0.75*(-6) = -4; integer counter from best
    assert torch.equal(out["critic"]["net.0.weight"], torch.full((1, 3), -4.0))
    assert torch.equal(out["critic"]["steps"], torch.tensor(40))
    # obs_norm statistics and other entries are best's, as copies
    for k, v in best["obs_norm"].items():
        assert torch.equal(out["obs_norm"][k], v)
        assert out["obs_norm"][k].data_ptr() != v.data_ptr()
    assert out["epoch"] == 40


def test_policy_state_does_not_mutate_inputs():
    best, init = _trainer_state(1.0, 5.0, 40), _trainer_state(-3.0, 0.0, 0)
    snapshot = copy.deepcopy((best, init))
    out = fuse_policy_state(best, init, 0.5)
    out["obs_norm"]["mean"].add_(100.0)
    out["actor"]["net.0.weight"].add_(100.0)
    out["obs_norm"]["extra"] = 1
    for state, ref in zip((best, init), snapshot, strict=True):
        assert set(state) == set(ref)
        assert "optim" in state
        for key in ("actor", "critic", "obs_norm"):
            assert set(state[key]) == set(ref[key])
            for k in state[key]:
                assert torch.equal(state[key][k], ref[key][k])


def test_policy_state_endpoints_and_param_keys():
    best, init = _trainer_state(1.0, 5.0, 40), _trainer_state(-3.0, 0.0, 0)
    out = fuse_policy_state(best, init, 0.0)
    assert torch.equal(out["actor"]["net.0.weight"], init["actor"]["net.0.weight"])
    assert torch.equal(out["obs_norm"]["mean"], best["obs_norm"]["mean"])
    # only the actor fused: the critic is copied from best
    out = fuse_policy_state(best, init, 0.0, param_keys=["actor"])
    assert torch.equal(out["critic"]["net.0.weight"], best["critic"]["net.0.weight"])


def test_policy_state_errors():
    best, init = _trainer_state(1.0, 5.0, 40), _trainer_state(-3.0, 0.0, 0)
    del init["critic"]
    with pytest.raises(FusionError, match="critic"):
        fuse_policy_state(best, init, 0.5)
    init = _trainer_state(-3.0, 0.0, 0)
    with pytest.raises(FusionError, match="policy"):
        fuse_policy_state(best, init, 0.5, param_keys=("actor", "policy"))
    init["critic"]["net.0.weight"] = torch.zeros(3, 1)
    with pytest.raises(FusionError, match=r"critic\.net\.0\.weight"):
        fuse_policy_state(best, init, 0.5)
    with pytest.raises(FusionError, match="alpha"):
        fuse_policy_state(best, _trainer_state(-3.0, 0.0, 0), 2.0)
    with pytest.raises(FusionError, match="optim"):
        fuse_policy_state(best, _trainer_state(-3.0, 0.0, 0), 0.5, param_keys=("actor", "optim"))
    with pytest.raises(TypeError):
        fuse_policy_state(best, _trainer_state(-3.0, 0.0, 0), 0.5, param_keys="actor")
