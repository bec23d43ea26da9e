"""Rewards: built-in ones, and LLM reward code from reply to compiled, dry-run reward function.

Pipeline (each step in its module): :mod:`~roska.reward.extract` (code from a reply),
:mod:`~roska.reward.checks` (static checks), :mod:`~roska.reward.compile` (TorchScript and the
dry run), :mod:`~roska.reward.pipeline` (the whole way), :mod:`~roska.reward.errors` (typed
failures carrying the execution-error feedback). Importing this package does not import torchrl.
"""

from roska.reward.checks import RewardSignature, check_source
from roska.reward.compile import (
    CompiledReward,
    DryRunReport,
    TermStats,
    compile_reward,
    dry_run,
    script_function,
)
from roska.reward.errors import (
    CompileError,
    DryRunError,
    NoCodeError,
    NonFiniteError,
    RewardError,
    RewardSyntaxError,
    RewardTimeoutError,
    SignatureError,
    UnsafeCodeError,
)
from roska.reward.extract import extract_code
from roska.reward.pipeline import (
    reward_from_file,
    reward_from_reply,
    reward_from_source,
    sample_reward_state,
)

__all__ = [
    "CompileError",
    "CompiledReward",
    "DryRunError",
    "DryRunReport",
    "NoCodeError",
    "NonFiniteError",
    "RewardError",
    "RewardSignature",
    "RewardSyntaxError",
    "RewardTimeoutError",
    "SignatureError",
    "TermStats",
    "UnsafeCodeError",
    "check_source",
    "compile_reward",
    "dry_run",
    "extract_code",
    "reward_from_file",
    "reward_from_reply",
    "reward_from_source",
    "sample_reward_state",
    "script_function",
]
