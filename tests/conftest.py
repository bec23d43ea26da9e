"""Shared test setup: headless rendering and offline litellm for every test process."""

import os

# Tests only (never in the package): render off-screen, and keep litellm from fetching its
# remote model-cost map at import (no network here).
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
