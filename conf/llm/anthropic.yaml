# Anthropic through litellm; needs ANTHROPIC_API_KEY. Anthropic has no `n`: one request per sample.
provider: litellm
model: anthropic/claude-sonnet-4-5
temperature: 1.0
timeout_s: 180.0
max_retries: 4
api_key_env: ANTHROPIC_API_KEY
max_tokens: 4096
