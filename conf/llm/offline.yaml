# The embedded, deterministic reward designer (no network, no key)
provider: offline
model: offline
