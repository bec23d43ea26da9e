"""Process helpers: children that die with their parent, memory ceilings, signal names."""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import resource
import signal

import torch

_PR_SET_PDEATHSIG = 1


def die_with_parent(parent_pid: int, sig: int = signal.SIGKILL) -> bool:
    """Ask the kernel to send ``sig`` to this process when its parent dies (Linux).

    ``PR_SET_PDEATHSIG``: a child of a run killed with ``kill -9`` (a dry run, a training
    worker) then never outlives it. If the parent already died before the call (the race the
    man page warns about), this process exits at once.

    Args:
        parent_pid: the PID of the parent this process must not outlive.
        sig: the signal to get.

    Returns:
        ``True`` when the kernel took the request (``False`` off Linux: nothing is set).
    """
    ok = False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        ok = libc.prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0
    except (OSError, AttributeError):
        ok = False
    if os.getppid() != parent_pid:
        os._exit(1)
    return ok


def limit_memory(limit_bytes: int) -> None:
    """Cap this process's address space (``RLIMIT_AS``) at ``limit_bytes`` (0: no cap).

    Allocations beyond it fail (``MemoryError`` in Python, an allocator error in torch) instead
    of the kernel's out-of-memory killer taking a process, perhaps another one.
    """
    if limit_bytes <= 0:
        return
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = limit_bytes if hard == resource.RLIM_INFINITY else min(limit_bytes, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))


def machine_memory_bytes() -> int:
    """Physical memory of the machine (``0`` when unknown)."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError):
        return 0


def describe_exit(exitcode: int | None) -> str:
    """``"killed by SIGSEGV"``, ``"exited with status 3"``... for a ``Process.exitcode``."""
    if exitcode is None:
        return "still running"
    if exitcode < 0:
        try:
            name = signal.Signals(-exitcode).name
        except ValueError:
            name = f"signal {-exitcode}"
        return f"killed by {name}"
    return f"exited with status {exitcode}"


def fix_torch_threads(n: int) -> None:
    """Set torch's intra-op threads of this process to ``n`` (``n <= 0``: leave them).

    torch's default follows ``OMP_NUM_THREADS`` (Hydra's joblib launcher sets 1 in its
    workers) or the machine's cores, and some CPU kernels round differently with another
    count: every roska process (the run's, each training worker) calls this at start-up with
    the config's ``torch_threads`` so that a seed gives the same numbers under any launcher.
    The environment is left as it is.
    """
    if n <= 0:
        return
    if torch.get_num_threads() != n:
        torch.set_num_threads(n)
