"""Reward designers: prompts, policy feedback, LLM clients, the response cache, the offline designer.

Importing :mod:`roska.llm` does not import litellm (about 3 s); :mod:`roska.llm.litellm_client`
does. Offline users: set ``LITELLM_LOCAL_MODEL_COST_MAP=True`` so litellm does not try to fetch
its cost map at import.
"""

from roska.llm.base import (
    CacheMissError,
    DesignContext,
    DesignRequest,
    LLMClient,
    LLMConfigError,
    LLMError,
    LLMRequestError,
    MissingAPIKeyError,
    Reply,
    RewardDesigner,
)
from roska.llm.factory import make_designer
from roska.llm.feedback import FeedbackStats, SeriesStats, policy_feedback, summarize
from roska.llm.offline import OfflineDesigner
from roska.llm.prompts import (
    PromptError,
    design_request,
    error_feedback_messages,
    feedback_messages,
    initial_messages,
    load_template,
    render,
)

__all__ = [
    "CacheMissError",
    "DesignContext",
    "DesignRequest",
    "FeedbackStats",
    "LLMClient",
    "LLMConfigError",
    "LLMError",
    "LLMRequestError",
    "MissingAPIKeyError",
    "OfflineDesigner",
    "PromptError",
    "Reply",
    "RewardDesigner",
    "SeriesStats",
    "design_request",
    "error_feedback_messages",
    "feedback_messages",
    "initial_messages",
    "load_template",
    "make_designer",
    "policy_feedback",
    "render",
    "summarize",
]
