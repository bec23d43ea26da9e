"""On-disk response cache: a run's LLM replies are recorded so the run can be replayed offline.

Each request is keyed by the SHA-256 of the canonical JSON of ``(model, messages, n,
temperature, seed)``; its replies are stored in ``<dir>/<key>.json`` together with the request
fields (so a cache file says what it answers). Files are written atomically: a temporary file in
the same directory, flushed and fsynced, then ``os.replace``-d over the target, so a crash never
leaves a half-written entry. A hit returns the recorded replies with ``cached=True`` and their
recorded usage (tokens, cost, latency), so cost accounting can tell replayed replies apart.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import tempfile
import time
from pathlib import Path
from typing import Any

from roska.llm.base import CacheMissError, DesignRequest, Reply, RewardDesigner

log = logging.getLogger(__name__)

CACHE_VERSION = 1


def cache_key(
    model: str,
    messages: list[dict[str, str]],
    n: int,
    temperature: float | None,
    seed: int | None,
) -> str:
    """The cache key of a request.

    Args:
        model (str): the model string.
        messages (list[dict[str, str]]): the chat messages.
        n (int): number of samples.
        temperature (float | None): sampling temperature.
        seed (int | None): the request seed.

    Returns:
        str: 64 hex digits.
    """
    payload = {
        "model": model,
        "messages": [{"role": m["role"], "content": m["content"]} for m in messages],
        "n": int(n),
        "temperature": None if temperature is None else float(temperature),
        "seed": None if seed is None else int(seed),
    }
    blob = json.dumps(payload, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (temporary file + ``os.replace``).

    Args:
        path (Path): target file; its directory must exist.
        text (str): contents (UTF-8).
    """
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


class ResponseCache:
    """A directory of recorded responses.

    Args:
        directory (str | Path): where entries live (created on first use).
    """

    def __init__(self, directory: str | Path) -> None:
        self.directory = Path(directory)

    def path(self, key: str) -> Path:
        """The file of entry ``key``.

        Args:
            key (str): a :func:`cache_key`.

        Returns:
            Path: ``<directory>/<key>.json``.
        """
        return self.directory / f"{key}.json"

    def get(self, key: str, n: int | None = None) -> list[Reply] | None:
        """The recorded replies of ``key``, marked ``cached=True``; ``None`` on a miss.

        An unreadable entry, or one with a different number of replies than ``n``, is a miss.

        Args:
            key (str): a :func:`cache_key`.
            n (int | None): expected number of replies.

        Returns:
            list[Reply] | None: the replies, or ``None``.
        """
        p = self.path(key)
        if not p.is_file():
            return None
        try:
            data = json.loads(p.read_text(encoding="utf-8"))
            replies = [Reply.from_dict(r) for r in data["replies"]]
        except (OSError, ValueError, KeyError, TypeError) as e:
            log.warning("ignoring unreadable cache entry %s: %s", p, e)
            return None
        if n is not None and len(replies) != n:
            return None
        return [_as_cached(r) for r in replies]

    def put(self, key: str, replies: list[Reply], request: dict[str, Any] | None = None) -> Path:
        """Record ``replies`` under ``key`` (atomically; replaces an older entry).

        Args:
            key (str): a :func:`cache_key`.
            replies (list[Reply]): the replies as the API returned them.
            request (dict[str, Any] | None): the request fields, stored for reference.

        Returns:
            Path: the entry's file.
        """
        self.directory.mkdir(parents=True, exist_ok=True)
        entry = {
            "version": CACHE_VERSION,
            "key": key,
            "created": time.time(),
            "request": request or {},
            "replies": [_stored(r) for r in replies],
        }
        p = self.path(key)
        atomic_write_text(p, json.dumps(entry, ensure_ascii=False, indent=1))
        return p

    def __len__(self) -> int:
        if not self.directory.is_dir():
            return 0
        return sum(1 for _ in self.directory.glob("*.json"))


def _stored(reply: Reply) -> dict[str, Any]:
    """A reply as stored (``cached`` is always recorded as ``False``).

    Args:
        reply (Reply): the reply.

    Returns:
        dict[str, Any]: its fields.
    """
    d = reply.to_dict()
    d["cached"] = False
    return d


def _as_cached(r: Reply) -> Reply:
    d = r.to_dict()
    d["cached"] = True
    return Reply(**d)


class CachedDesigner:
    """Wraps a designer with a :class:`ResponseCache` (record, or replay only).

    Args:
        inner (RewardDesigner | None): the designer to call on a miss (``None``: replay only).
        cache (ResponseCache): the cache.
        model (str | None): model part of the key (default: ``inner.model``).
        temperature (float | None): temperature part of the key (default:
            ``inner.temperature`` if it has one).
        replay (bool): never call ``inner``; a miss raises :class:`CacheMissError`.

    Attributes:
        hits: requests answered from the cache.
        misses: requests sent to ``inner``.
    """

    def __init__(
        self,
        inner: RewardDesigner | None,
        cache: ResponseCache,
        model: str | None = None,
        temperature: float | None = None,
        replay: bool = False,
    ) -> None:
        if inner is None and not replay:
            raise ValueError("CachedDesigner needs an inner designer unless replay=True")
        if model is None:
            if inner is None:
                raise ValueError("replay-only CachedDesigner needs the model name")
            model = inner.model
        if temperature is None and inner is not None:
            temperature = getattr(inner, "temperature", None)
        self.inner = inner
        self.cache = cache
        self.model = model
        self.temperature = temperature
        self.replay = replay
        self.hits = 0
        self.misses = 0

    def key(self, request: DesignRequest) -> str:
        """The cache key of ``request``.

        Args:
            request (DesignRequest): the request.

        Returns:
            str: see :func:`cache_key`.
        """
        return cache_key(self.model, request.messages, request.n, self.temperature, request.seed)

    def generate(self, request: DesignRequest) -> list[Reply]:
        """Replies from the cache, else from ``inner`` (then recorded).

        Args:
            request (DesignRequest): the request.

        Returns:
            list[Reply]: ``request.n`` replies (``cached=True`` on a hit).

        Raises:
            CacheMissError: in replay mode, when the request was never recorded.
        """
        key = self.key(request)
        hit = self.cache.get(key, request.n)
        if hit is not None:
            self.hits += 1
            return hit
        if self.replay or self.inner is None:
            raise CacheMissError(
                f"replay: no recorded response for this request (key {key[:12]}...) in "
                f"{self.cache.directory}"
            )
        self.misses += 1
        replies = self.inner.generate(request)
        self.cache.put(
            key,
            replies,
            {
                "model": self.model,
                "n": request.n,
                "temperature": self.temperature,
                "seed": request.seed,
                "messages": request.messages,
            },
        )
        return replies
