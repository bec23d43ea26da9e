"""The embedded reward designer: requests in, markdown replies with reward code out."""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from roska.llm.base import DesignContext, DesignRequest, Reply, estimate_tokens
from roska.llm.offline.design import Design, Fingerprint, parse_design
from roska.llm.offline.drift import DEFAULT_DRIFT, profile_for, resolve_drift, revise
from roska.llm.offline.families import family_for
from roska.llm.offline.library import Family, OfflineDesignError, TermDef
from roska.llm.offline.render import describe, render_code
from roska.llm.offline.rules import Revision, apply_rules
from roska.llm.offline.sampling import REWRITE_EMPHASIS, random_design

MODEL_NAME = "roska-offline"

#: ``rng -> (design, notes)``: one draw of a sample
Draw = Callable[[np.random.Generator], tuple[Design, list[str]]]


class OfflineDesigner:
    """The embedded reward designer.

    One instance serves one run: it remembers every design it wrote (and, when given the run
    directory, those stored there by an earlier process of the same run) and never writes one
    twice. Everything is drawn from generators seeded by ``(seed, request.seed, round, hash of
    the request's context)``: the same request, seed and history give the same replies.

    Args:
        seed (int): the designer's own seed (combined with each request's seed).
        drift (float | str): how far revisions move, in [0, 1] or a name of
            :data:`~roska.llm.offline.drift.DRIFT_LEVELS` (default: GPT-4o's revisions).
        run_dir (str | Path | None): the run directory; designs in its
            ``rounds/b*/ask*/replies.json`` count as already written.
        max_redraws (int): draws of a sample before giving up on a design not yet written.

    Attributes:
        model: ``"roska-offline"``.
        temperature: ``None`` (not a sampling model).
    """

    model = MODEL_NAME
    temperature = None

    def __init__(
        self,
        seed: int = 0,
        drift: float | str = DEFAULT_DRIFT,
        run_dir: str | Path | None = None,
        max_redraws: int = 60,
    ) -> None:
        self.seed = int(seed)
        self.drift = resolve_drift(drift)
        self.profile = profile_for(self.drift)
        self.run_dir = None if run_dir is None else Path(run_dir)
        self.max_redraws = max(2, int(max_redraws))
        self._seen: set[Fingerprint] = set()
        self._loaded = self.run_dir is None

    @property
    def seen(self) -> frozenset[Fingerprint]:
        """Fingerprints of the designs written so far in this run."""
        self._load_stored()
        return frozenset(self._seen)

    # -- public --------------------------------------------------------------------------------
    def generate(self, request: DesignRequest) -> list[Reply]:
        """Write ``request.n`` reward functions for ``request.context``.

        Args:
            request (DesignRequest): the request (its ``context`` is required).

        Returns:
            list[Reply]: markdown replies, ``model="roska-offline"``, cost 0, estimated tokens.

        Raises:
            ValueError: when the request has no context.
            OfflineDesignError: when the task has no term library.
        """
        ctx = request.context
        if ctx is None:
            raise ValueError("the offline designer reads DesignRequest.context; it is None")
        t0 = time.perf_counter()
        designs, prose = self.design(ctx, request.n, request.seed)
        spec = ctx.reward_state_spec
        prompt_tokens = sum(estimate_tokens(m.get("content", "")) for m in request.messages)
        share = [
            prompt_tokens // request.n + (1 if i < prompt_tokens % request.n else 0)
            for i in range(request.n)
        ]
        latency = time.perf_counter() - t0
        replies = []
        for i, (d, p) in enumerate(zip(designs, prose, strict=True)):
            text = f"{p}\n\n```python\n{render_code(d, spec)}```\n"
            replies.append(
                Reply(
                    text=text,
                    model=MODEL_NAME,
                    prompt_tokens=share[i],
                    completion_tokens=estimate_tokens(text),
                    cost_usd=0.0,
                    cached=False,
                    latency_s=latency,
                    note="token counts estimated (max of words and characters/4), no tokenizer",
                )
            )
        return replies

    def design(
        self, ctx: DesignContext, n: int, request_seed: int | None = None
    ) -> tuple[list[Design], list[str]]:
        """The ``n`` designs for a context, and the prose introducing each.

        Every design differs from the best one, from the failed one and from every design this
        designer wrote in the run; they are remembered as written.

        Args:
            ctx (DesignContext): the request's context.
            n (int): number of samples.
            request_seed (int | None): the request's seed.

        Returns:
            tuple[list[Design], list[str]]: designs and their prose.

        Raises:
            OfflineDesignError: when the task has no term library, or no new design can be
                drawn.
        """
        self._load_stored()
        spec = ctx.reward_state_spec
        fam = family_for(spec)
        avail = fam.available(spec)
        seq = self._seed_sequence(ctx, n, request_seed)
        plan_rng, *rngs = (np.random.default_rng(s) for s in seq.spawn(n + 1))
        best = _best_design(ctx, fam, avail)
        avoid = set(self._seen)
        avoid |= {d.fingerprint() for d in (best, parse_design(ctx.failed_code)) if d is not None}
        draws, heads = self._plan(ctx, fam, avail, best, n, plan_rng)
        fallback_origin = "fresh" if best is None and ctx.feedback is None else "rewrite"
        designs, prose = [], []
        for k in range(n):
            d, notes = self._new(
                draws[k], rngs[k], avoid, fam, avail, ctx.task_name, fallback_origin
            )
            d.round, d.sample = ctx.round_index, k
            avoid.add(d.fingerprint())
            designs.append(d)
            prose.append(self._prose(fam, d, ctx, heads[k] + notes))
        self._seen |= {d.fingerprint() for d in designs}
        return designs, prose

    # -- planning ------------------------------------------------------------------------------
    def _plan(
        self,
        ctx: DesignContext,
        fam: Family,
        avail: list[TermDef],
        best: Design | None,
        n: int,
        rng: np.random.Generator,
    ) -> tuple[list[Draw], list[list[str]]]:
        """What each sample draws, and the notes it starts with."""

        def fresh(r: np.random.Generator) -> tuple[Design, list[str]]:
            return random_design(fam, avail, ctx.task_name, r), []

        if ctx.error_feedback is not None:
            head = (
                "The previous reward function failed with the error above, so I start again "
                "from scratch with a new design."
            )
            return [fresh] * n, [[head]] * n
        if ctx.feedback is None and best is None:
            head = "Reward design {k} of {n} for the {task} task: {what}."
            return [fresh] * n, [
                [head.format(k=k + 1, n=n, task=ctx.task_name, what=ctx.description)]
                for k in range(n)
            ]
        if best is None:
            note = (
                "The best reward so far carries no `# roska-design:` line I can read, so I "
                "rewrite it with a fresh design that puts the task-aligned term first."
            )
            return self._rewrites(fam, avail, ctx, None, n, rng), [[note]] * n
        if ctx.feedback is None:
            rev = Revision(fam, best, best.copy(), None)
            rev.notes.append("No measurements came with the best reward; I vary it.")
        else:
            rev = apply_rules(fam, best, ctx.feedback)
        if rev.rewrite:
            return self._rewrites(fam, avail, ctx, best, n, rng), [list(rev.notes)] * n

        def revision(r: np.random.Generator) -> tuple[Design, list[str]]:
            return revise(rev, avail, self.profile, r, ctx.round_index)

        return [revision] * n, [list(rev.notes)] * n

    def _rewrites(
        self,
        fam: Family,
        avail: list[TermDef],
        ctx: DesignContext,
        best: Design | None,
        n: int,
        rng: np.random.Generator,
    ) -> list[Draw]:
        """Rewrites: each sample a task-aligned term/transform other than the best's, in drawn
        order (all of them before any repeats), emphasised; the rest drawn from the library."""
        combos = [(t.name, tr.name) for t in avail if t.primary for tr in t.transforms]
        old = next(
            (
                (c.name, c.transform)
                for c in (best.terms if best else [])
                if fam.term(c.name).primary
            ),
            None,
        )
        combos = [c for c in combos if c != old] or combos
        combos = [combos[int(i)] for i in rng.permutation(len(combos))]

        def rewrite(combo: tuple[str, str]) -> Draw:
            def draw(r: np.random.Generator) -> tuple[Design, list[str]]:
                d = random_design(fam, avail, ctx.task_name, r, REWRITE_EMPHASIS, combo)
                d.origin = "rewrite"
                return d, []

            return draw

        return [rewrite(combos[k % len(combos)]) for k in range(n)]

    def _new(
        self,
        draw: Draw,
        rng: np.random.Generator,
        avoid: set[Fingerprint],
        fam: Family,
        avail: list[TermDef],
        task: str,
        fallback_origin: str,
    ) -> tuple[Design, list[str]]:
        """Draw until the design is not in ``avoid``; after half the tries, from the library."""
        for attempt in range(self.max_redraws):
            if attempt < self.max_redraws // 2:
                d, notes = draw(rng)
            else:
                d, notes = random_design(fam, avail, task, rng), []
                d.origin = fallback_origin
            if d.fingerprint() not in avoid:
                return d, notes
        raise OfflineDesignError(
            f"no reward design not yet written in this run after {self.max_redraws} draws"
        )

    # -- memory and seeding --------------------------------------------------------------------
    def _load_stored(self) -> None:
        """Count the designs of the replies stored in the run directory as written (once)."""
        if self._loaded or self.run_dir is None:
            return
        self._loaded = True
        for path in sorted(self.run_dir.glob("rounds/b*/ask*/replies.json")):
            try:
                items = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                continue
            for item in items if isinstance(items, list) else ():
                text = item.get("text") if isinstance(item, dict) else None
                d = parse_design(text) if isinstance(text, str) else None
                if d is not None:
                    self._seen.add(d.fingerprint())

    def _seed_sequence(
        self, ctx: DesignContext, n: int, request_seed: int | None
    ) -> np.random.SeedSequence:
        payload = json.dumps(
            {
                "task": ctx.task_name,
                "round": ctx.round_index,
                "n": n,
                "best": ctx.best_code,
                "error": ctx.error_feedback,
                "failed": ctx.failed_code,
                "feedback": ctx.feedback.to_dict() if ctx.feedback is not None else None,
                "inputs": sorted(ctx.reward_state_spec),
            },
            sort_keys=True,
        )
        digest = int(hashlib.sha256(payload.encode("utf-8")).hexdigest()[:16], 16)
        rs = 0 if request_seed is None else int(request_seed) & 0xFFFFFFFF
        return np.random.SeedSequence([self.seed & 0xFFFFFFFF, rs, int(ctx.round_index), digest])

    # -- prose ---------------------------------------------------------------------------------
    def _prose(self, fam: Family, d: Design, ctx: DesignContext, head: list[str]) -> str:
        parts = []
        if (ctx.feedback is not None or ctx.best_code is not None) and ctx.error_feedback is None:
            parts.append("Analysis of the policy feedback:")
        parts += head
        parts.append("")
        parts.append(
            f"The new reward ({d.origin} design, sample {d.sample + 1}) adds these components; "
            "each is a weighted, signed contribution and the total is their sum:"
        )
        parts += [describe(fam.term(c.name), c) for c in d.terms]
        return "\n".join(parts)


def _best_design(ctx: DesignContext, fam: Family, avail: list[TermDef]) -> Design | None:
    """The design of the best code, restricted to the terms this task supports."""
    best = parse_design(ctx.best_code) if ctx.best_code else None
    if best is None or best.family != fam.name:
        return None
    names = {t.name for t in avail}
    best.terms = [t for t in best.terms if t.name in names]
    return best if best.terms else None
