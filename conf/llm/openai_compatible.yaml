# Any OpenAI-compatible server (vLLM, llama.cpp's server, LM Studio, TGI...) through litellm's
# openai/ route: llm=openai_compatible llm.model=openai/<served model name>
# [llm.api_base=http://host:port/v1]. No key needed at a local api_base (a placeholder is sent);
# for a remote server that wants one, name its variable: llm.api_key_env=MY_SERVER_KEY.
# litellm has no price for such models: set llm.price.prompt_per_1m / completion_per_1m
# (US dollars per million tokens) to have the run's cost counted.
provider: litellm
model: openai/my-model
temperature: 1.0
timeout_s: 600.0
max_retries: 2
api_base: http://localhost:8000/v1
