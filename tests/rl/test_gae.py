"""GAE as the trainer configures it (torchrl's GAE, average_gae=False), against hand values."""

import pytest
import torch
from tensordict import TensorDict
from torch import nn
from torchrl.modules import ValueOperator
from torchrl.objectives.value import GAE


def _identity_critic():
    lin = nn.Linear(1, 1)
    with torch.no_grad():
        lin.weight.fill_(1.0)
        lin.bias.zero_()
    return ValueOperator(lin, in_keys=["observation"])  # V(s) = s


def _batch(terminated_last: bool):
    obs = torch.tensor([0.5, 1.0, 1.5]).view(1, 3, 1)
    nxt = torch.tensor([1.0, 1.5, 2.0]).view(1, 3, 1)
    done = torch.tensor([False, False, True]).view(1, 3, 1)
    term = done if terminated_last else torch.zeros_like(done)
    return TensorDict(
        {
            "observation": obs,
            "next": {
                "observation": nxt,
                "reward": torch.tensor([1.0, 2.0, 3.0]).view(1, 3, 1),
                "done": done,
                "terminated": term,
            },
        },
        batch_size=[1, 3],
    )


@pytest.mark.parametrize(
    "terminated_last, expected",
    [
        # gamma 0.9, lambda 0.8, V = [0.5, 1.0, 1.5], V' = [1.0, 1.5, 2.0], r = [1, 2, 3]
        # terminated at t=2: delta = [1 + .9 - .5, 2 + 1.35 - 1, 3 - 1.5] = [1.4, 2.35, 1.5]
        #   A2 = 1.5, A1 = 2.35 + .72 * 1.5 = 3.43, A0 = 1.4 + .72 * 3.43 = 3.8696
        (True, [3.8696, 3.43, 1.5]),
        # truncated at t=2 (bootstrapped): delta2 = 3 + .9 * 2 - 1.5 = 3.3
        #   A1 = 2.35 + .72 * 3.3 = 4.726, A0 = 1.4 + .72 * 4.726 = 4.80272
        (False, [4.80272, 4.726, 3.3]),
    ],
)
def test_gae_by_hand(terminated_last, expected):
    gae = GAE(gamma=0.9, lmbda=0.8, value_network=_identity_critic(), average_gae=False)
    td = _batch(terminated_last)
    with torch.no_grad():
        gae(td)
    adv = td["advantage"].view(-1).tolist()
    assert adv == pytest.approx(expected, abs=1e-5)
    # value target = advantage + V(s)
    assert td["value_target"].view(-1).tolist() == pytest.approx(
        [a + v for a, v in zip(expected, [0.5, 1.0, 1.5], strict=True)], abs=1e-5
    )
