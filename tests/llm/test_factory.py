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


@pytest.mark.parametrize("name", ["offline", "openai", "anthropic", "ollama"])
def test_hydra_composes_llm_group(name):
    from hydra import compose, initialize_config_dir

    from roska.config import register_configs, to_dataclass

    register_configs()
    with initialize_config_dir(config_dir=str(CONF.parent), version_base="1.3"):
        cfg = to_dataclass(compose(config_name="config", overrides=[f"llm={name}"]))
    assert cfg.llm == _cfg(name)
