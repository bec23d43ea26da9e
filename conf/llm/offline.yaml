# The embedded, deterministic reward designer (no network)
provider: offline
model: offline
