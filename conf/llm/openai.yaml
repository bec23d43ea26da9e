# OpenAI through litellm (the paper used GPT-4o); needs OPENAI_API_KEY in the environment.
# Samples K rewards in one request (OpenAI supports n). Replies are cached in <run dir>/llm_cache.
provider: litellm
model: gpt-4o
temperature: 1.0
timeout_s: 120.0
max_retries: 4
api_key_env: OPENAI_API_KEY
