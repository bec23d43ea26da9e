# A local Ollama server through litellm (no key). Ollama has no `n`: one request per sample.
provider: litellm
model: ollama/llama3.1
temperature: 1.0
timeout_s: 600.0
max_retries: 2
api_base: http://localhost:11434
