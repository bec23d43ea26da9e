"""Shared fixtures of the roska.llm tests.

litellm fetches a remote model cost map at import unless ``LITELLM_LOCAL_MODEL_COST_MAP`` is set;
set it here, before any test module imports litellm, so the tests never touch the network.
"""

import os

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")

import pytest  # noqa: E402
import torch  # noqa: E402


def pytest_configure(config):
    # pydantic (imported by litellm) warns about litellm's TypedDicts; not ours to fix
    config.addinivalue_line("filterwarnings", "ignore:.*ReadOnly.*:UserWarning")


@pytest.fixture(scope="session")
def tasks():
    """Real tasks by name, built on first use: 6 copies, a few random steps in.

    ``tasks[name]`` skips the calling test when the task cannot be built (another component's
    failure, reported by its own tests).
    """
    from roska.envs import make_task

    built = {}

    class Tasks:
        def __getitem__(self, name):
            if name not in built:
                try:
                    task = make_task(name, num_envs=6)
                except Exception as e:  # pragma: no cover - depends on the env package
                    built[name] = e
                else:
                    g = torch.Generator().manual_seed(0)
                    for _ in range(3):
                        task.step(torch.rand(task.num_envs, task.action_dim, generator=g) * 2 - 1)
                    built[name] = task
            got = built[name]
            if isinstance(got, Exception):
                pytest.skip(f"task {name!r} cannot be built: {type(got).__name__}: {got}")
            return got

    yield Tasks()
    for task in built.values():
        if not isinstance(task, Exception):
            task.close()
