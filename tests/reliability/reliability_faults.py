"""Jobs that fail the way a hostile reward can make them fail, for the worker-pool tests.

Imported by the spawned workers (pytest puts this directory on ``sys.path``); the job's key
says what to do.
"""

import ctypes
import os
import signal
import time

from roska.records import JobResult


def run_faulty(job, progress):
    kind = job.key.split("_")[0]
    if kind == "segv":
        os.kill(os.getpid(), signal.SIGSEGV)
    if kind == "oob":  # an out-of-bounds write through a null pointer: a real segfault
        ctypes.memset(0, 1, 1)
    if kind == "hang":
        progress(0.01)  # one epoch, then nothing
        time.sleep(3600)
    if kind == "busy":  # says it is in the job, then neither reads its pipe nor returns
        os.makedirs(job.out_dir, exist_ok=True)
        with open(os.path.join(job.out_dir, "busy"), "w") as f:
            f.write(str(os.getpid()))
        time.sleep(3600)
    if kind == "alloc":
        blocks = []
        for _ in range(1000):  # 1 GiB at a time until the ceiling stops it
            blocks.append(bytearray(2**30))
    if kind == "raise":
        raise RuntimeError("a bug outside the job's own handling")
    for _ in range(3):
        progress(0.01)
    return JobResult(key=job.key, status="ok", epochs=3, frames=3, state_path=None)
