"""Build the configured reward designer from an :class:`~roska.config.LLMConfig`.

The designers of roska's own are imported here at the top; only
:mod:`roska.llm.litellm_client` is imported where ``provider: litellm`` asks for it, because
importing litellm takes seconds (``python -X importtime``: litellm 13.3 s against 1.2 s for
this module with all it imports, on a busy two-core machine), and an offline, files or replayed
run never needs it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from roska.config import LLMConfig
from roska.llm.base import LLMConfigError, RewardDesigner
from roska.llm.cache import CachedDesigner, ResponseCache
from roska.llm.files import FileDesigner
from roska.llm.offline import OfflineDesigner

#: providers :func:`make_designer` knows
PROVIDERS = ("offline", "litellm", "files")


def cache_dir_for(cfg: LLMConfig, run_dir: str | Path | None) -> Path | None:
    """Where the response cache lives: ``cfg.cache_dir``, else ``<run_dir>/llm_cache``.

    Args:
        cfg (LLMConfig): the designer's config.
        run_dir (str | Path | None): the run directory.

    Returns:
        Path | None: the directory, or ``None`` (no cache) when neither is set.
    """
    if cfg.cache_dir:
        return Path(cfg.cache_dir)
    if run_dir is not None:
        return Path(run_dir) / "llm_cache"
    return None


def _price(cfg: LLMConfig) -> tuple[float | None, float | None] | None:
    """``llm.price`` as ``(prompt, completion)`` US dollars per million tokens (``None``: unset)."""
    price = getattr(cfg, "price", None)
    if price is None or (price.prompt_per_1m is None and price.completion_per_1m is None):
        return None
    return price.prompt_per_1m, price.completion_per_1m


def make_designer(
    cfg: LLMConfig, run_dir: str | Path | None = None, seed: int = 0, **client_kwargs: Any
) -> RewardDesigner:
    """The reward designer ``cfg`` describes.

    * ``provider: offline`` -> :class:`~roska.llm.offline.OfflineDesigner` (seeded with ``seed``,
      moving as ``cfg.drift`` says, remembering the designs stored under ``run_dir``); it does
      not depend on the method: every method gets the same designer;
    * ``provider: files`` -> :class:`~roska.llm.files.FileDesigner`: the ``*.md`` replies and
      ``*.py`` reward files of ``cfg.path``, in name order, ``K`` per request, cycling (it
      starts where the run's stored replies under ``run_dir`` leave off);
    * ``provider: litellm`` -> :class:`~roska.llm.litellm_client.LiteLLMClient` for
      ``cfg.model``, wrapped by :class:`~roska.llm.cache.CachedDesigner` when a cache directory
      is known (see :func:`cache_dir_for`) and ``cfg.cache`` is on. With ``cfg.replay`` the
      replies come from the cache only: no API call, no key needed, a miss is an error.

    The key check happens here, at start-up: a missing key raises
    :class:`~roska.llm.base.MissingAPIKeyError` naming the variable. A server on this machine
    (``api_base`` at localhost: ``llm=ollama``, ``llm=openai_compatible``) or
    ``llm.api_key_env=""`` needs none. ``llm.price`` (US dollars per million tokens) replaces
    litellm's cost map for the client's calls.

    Args:
        cfg (LLMConfig): the designer's config.
        run_dir (str | Path | None): the run directory (default home of the cache).
        seed (int): seed of the offline designer (each request brings its own seed too).
        **client_kwargs (Any): extra :class:`LiteLLMClient` arguments (tests: ``mock_response``,
            ``completion_fn``, ``sleep_fn``).

    Returns:
        RewardDesigner: the designer.

    Raises:
        LLMConfigError: unknown provider, replay without a cache directory, an
            ``llm.drift`` outside [0, 1], or (``files``) an ``llm.path`` that is empty, not a
            directory or without ``*.md``/``*.py`` files.
        MissingAPIKeyError: the provider's key is not set.
    """
    provider = (cfg.provider or "").strip().lower()
    if provider == "offline":
        try:
            return OfflineDesigner(seed=seed, drift=getattr(cfg, "drift", 0.3), run_dir=run_dir)
        except ValueError as err:
            raise LLMConfigError(str(err)) from None
    if provider == "files":
        return FileDesigner(getattr(cfg, "path", ""), run_dir=run_dir)
    if provider == "litellm":
        directory = cache_dir_for(cfg, run_dir) if (cfg.cache or cfg.replay) else None
        if cfg.replay:
            if directory is None:
                raise LLMConfigError("llm.replay needs llm.cache_dir or a run directory")
            return CachedDesigner(
                None, ResponseCache(directory), cfg.model, cfg.temperature, replay=True
            )
        # the one import inside a function: litellm's import time (see the module's docstring)
        from roska.llm.litellm_client import LiteLLMClient

        client = LiteLLMClient(
            model=cfg.model,
            temperature=cfg.temperature,
            timeout_s=cfg.timeout_s,
            max_retries=cfg.max_retries,
            api_base=cfg.api_base,
            api_key_env=cfg.api_key_env,
            max_tokens=cfg.max_tokens,
            price_per_1m=_price(cfg),
            **client_kwargs,
        )
        if directory is None:
            return client
        return CachedDesigner(client, ResponseCache(directory))
    raise LLMConfigError(
        f"llm.provider: unknown provider {cfg.provider!r}; expected one of {', '.join(PROVIDERS)} "
        "(any litellm model goes through provider: litellm with its model string)"
    )
