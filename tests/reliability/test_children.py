"""Children never outlive the run: a dry run's forked child dies with its parent."""

import os
import subprocess
import sys
import time

import pytest
from doubles import gone_within

pytestmark = pytest.mark.process

CODE = """
import time
from roska.reward.compile import _in_child

print("ready", flush=True)
_in_child(lambda: time.sleep(600), timeout_s=600, memory_limit_mb=100)
"""


def _children(pid):
    try:
        with open(f"/proc/{pid}/task/{pid}/children") as f:
            return [int(x) for x in f.read().split()]
    except FileNotFoundError:
        return []


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_a_dry_run_child_dies_with_a_killed_run():
    parent = subprocess.Popen([sys.executable, "-c", CODE], stdout=subprocess.PIPE, text=True)
    assert parent.stdout.readline().strip() == "ready"
    deadline = time.monotonic() + 30
    kids = []
    while not kids and time.monotonic() < deadline:
        kids = _children(parent.pid)
        time.sleep(0.1)
    assert kids, "no dry-run child appeared"
    parent.kill()
    parent.wait()
    child = kids[0]
    if not gone_within(child, 10):
        os.kill(child, 9)
        pytest.fail("the dry-run child outlived its parent")
