"""Tests of roska.llm.factory and the conf/llm configs."""

from pathlib import Path

import pytest
from omegaconf import OmegaConf

from roska.config import LLMConfig
from roska.llm.base import LLMConfigError, MissingAPIKeyError
from roska.llm.cache import CachedDesigner
from roska.llm.factory import make_designer
from roska.llm.offline import OfflineDesigner

CONF = Path(__file__).resolve().parents[2] / "conf" / "llm"


def _cfg(name):
    schema = OmegaConf.structured(LLMConfig)
    return OmegaConf.to_object(OmegaConf.merge(schema, OmegaConf.load(CONF / f"{name}.yaml")))


def test_configs_validate():
    assert _cfg("offline").provider == "offline" and _cfg("offline").drift == 0.3
    assert _cfg("openai").model == "gpt-4o" and _cfg("openai").api_key_env == "OPENAI_API_KEY"
    assert _cfg("anthropic").model.startswith("anthropic/")
    assert _cfg("ollama").api_base == "http://localhost:11434"
    local = _cfg("openai_compatible")
    assert local.model.startswith("openai/") and local.api_base == "http://localhost:8000/v1"
    assert local.api_key_env is None and not local.price.is_set


def test_offline_default():
    d = make_designer(LLMConfig(), None, seed=3)
    assert isinstance(d, OfflineDesigner) and d.seed == 3 and d.model == "roska-offline"


@pytest.mark.parametrize(
    "name,var", [("openai", "OPENAI_API_KEY"), ("anthropic", "ANTHROPIC_API_KEY")]
)
def test_missing_key_fails_at_start_up(monkeypatch, name, var):
    monkeypatch.delenv(var, raising=False)
    with pytest.raises(MissingAPIKeyError, match=var):
        make_designer(_cfg(name), None)


def test_litellm_is_cached_in_run_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test-not-real")
    d = make_designer(_cfg("openai"), tmp_path)
    assert isinstance(d, CachedDesigner) and d.cache.directory == tmp_path / "llm_cache"
    assert d.model == "gpt-4o" and d.temperature == 1.0


def test_ollama_needs_no_key_and_replay_needs_none(tmp_path, monkeypatch):
    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    assert make_designer(_cfg("ollama"), tmp_path).inner.provider == "ollama"
    cfg = _cfg("openai")
    cfg.replay = True
    d = make_designer(cfg, tmp_path)
    assert d.replay and d.inner is None
    cfg.cache_dir = None
    with pytest.raises(LLMConfigError, match="replay"):
        make_designer(cfg, None)


def test_unknown_provider():
    with pytest.raises(LLMConfigError, match="unknown provider 'openia'"):
        make_designer(LLMConfig(provider="openia"), None)


@pytest.mark.parametrize("name", ["offline", "openai", "anthropic", "ollama", "openai_compatible"])
def test_hydra_composes_llm_group(name):
    from hydra import compose, initialize_config_dir

    from roska.config import register_configs, to_dataclass

    register_configs()
    with initialize_config_dir(config_dir=str(CONF.parent), version_base="1.3"):
        cfg = to_dataclass(compose(config_name="config", overrides=[f"llm={name}"]))
    assert cfg.llm == _cfg(name)


def _mocked(calls):
    """A completion function that records its kwargs and answers through litellm's mock."""
    import litellm

    def completion(**kw):
        calls.append(kw)
        return litellm.completion(**{**kw, "mock_response": "```python\nx = 1\n```"})

    return completion


@pytest.mark.parametrize("env_key", [None, "sk-real-key-must-not-leave"])
def test_openai_compatible_local_server_needs_no_key(tmp_path, monkeypatch, env_key):
    from roska.llm.base import DesignRequest
    from roska.llm.litellm_client import NO_KEY

    if env_key is None:
        monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    else:
        monkeypatch.setenv("OPENAI_API_KEY", env_key)
    calls = []
    d = make_designer(_cfg("openai_compatible"), tmp_path, completion_fn=_mocked(calls),
                      check_key=True)
    assert isinstance(d, CachedDesigner) and d.inner.provider == "openai"
    (reply,) = d.generate(DesignRequest([{"role": "user", "content": "hi"}], 1, 0))
    assert reply.text.startswith("```python")
    # a placeholder key goes to the local server, never the environment's OpenAI key
    assert calls[0]["api_key"] == NO_KEY and calls[0]["api_base"] == "http://localhost:8000/v1"


def test_empty_api_key_env_needs_no_key_and_a_remote_base_still_does(monkeypatch):
    from roska.llm.litellm_client import NO_KEY, check_api_key, is_local_base

    monkeypatch.delenv("OPENAI_API_KEY", raising=False)
    assert check_api_key("openai/m", api_key_env="", api_base="https://llm.example.com/v1") == NO_KEY
    with pytest.raises(MissingAPIKeyError, match="OPENAI_API_KEY"):
        check_api_key("openai/m", api_base="https://llm.example.com/v1")
    monkeypatch.setenv("MY_SERVER_KEY", "k")  # a local server that wants a key gets it
    assert check_api_key("openai/m", "MY_SERVER_KEY", "http://localhost:8000/v1") == "k"
    assert all(is_local_base(b) for b in ("http://localhost:8000/v1", "http://127.0.0.1:1234",
                                           "http://[::1]:8000", "localhost:8000"))
    assert not any(is_local_base(b) for b in (None, "", "https://api.openai.com/v1",
                                              "http://localhost.example.com"))


def test_llm_price_overrides_the_cost_map(tmp_path, monkeypatch):
    from roska.llm.base import DesignRequest

    cfg = _cfg("openai_compatible")
    cfg.price.prompt_per_1m, cfg.price.completion_per_1m = 2.0, 8.0
    d = make_designer(cfg, tmp_path, completion_fn=_mocked([]))
    assert d.inner.price_per_1m == (2.0, 8.0)
    replies = d.generate(DesignRequest([{"role": "user", "content": "hi"}], 2, 0))
    call = d.inner.calls[0]
    expected = (call.prompt_tokens * 2.0 + call.completion_tokens * 8.0) / 1e6
    assert expected > 0 and call.cost_usd == pytest.approx(expected) and call.note is None
    assert sum(r.cost_usd for r in replies) == pytest.approx(expected)
    # one price alone: the other kind of token is free
    cfg.price.prompt_per_1m, cfg.price.completion_per_1m = None, 8.0
    assert make_designer(cfg, None, completion_fn=_mocked([])).price_per_1m == (0.0, 8.0)


@pytest.mark.parametrize(
    "override, message",
    [("llm.price.prompt_per_1m=-1", "llm.price.prompt_per_1m: must be a finite price >= 0"),
     ("llm.price.completion_per_1m=inf", "llm.price.completion_per_1m: must be a finite")],
)
def test_a_bad_price_fails_naming_the_key(override, message):
    from hydra import compose, initialize_config_dir

    from roska.config import ConfigError, register_configs, to_dataclass

    register_configs()
    with initialize_config_dir(config_dir=str(CONF.parent), version_base="1.3"):
        cfg = compose(config_name="config", overrides=["llm=openai_compatible", override])
    with pytest.raises(ConfigError, match=message):
        to_dataclass(cfg)
