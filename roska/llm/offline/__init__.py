"""The embedded offline reward designer (``llm=offline``): a stand-in for an LLM, no network.

It writes complete, TorchScript-compatible reward functions as *text*, from a library of reward
terms per task family, and answers feedback with the paper's analysis rules followed by a
revision drawn as GPT-4o's revisions move. Its replies are markdown (prose + one fenced python
block), exactly like an LLM's, and go through the same extraction, checks and compilation. It
does not know which method asked: every method gets the same designer.

Modules:

* :mod:`~roska.llm.offline.transforms`: the transform table (code templates, flat-term repair);
* :mod:`~roska.llm.offline.library`: the term libraries (one table per family), helpers;
* :mod:`~roska.llm.offline.generic`: the generic library, built from the field table of a task
  no family knows (distances to targets, velocities, action costs, posture);
* :mod:`~roska.llm.offline.families`: which of those a task gets (family detection);
* :mod:`~roska.llm.offline.design`: a design, its fingerprint and its ``# roska-design:`` JSON;
* :mod:`~roska.llm.offline.render`: a design as python source and prose;
* :mod:`~roska.llm.offline.rules`: the analysis rules, registered objects applied in order;
* :mod:`~roska.llm.offline.sampling`: designs drawn from the library;
* :mod:`~roska.llm.offline.drift`: the ``llm.drift`` profiles and the revision draw;
* :mod:`~roska.llm.offline.designer`: :class:`OfflineDesigner`.

What a request gets: the initial round and an execution error, ``K`` designs drawn from the
library (sample ``k`` from its own generator); feedback with a near-zero task score (or best code
without a design line), ``K`` rewrites emphasising another task-aligned term/transform; other
feedback, the rules' edits of the best design, then per sample a revision drawn from the drift
profile. No design is written twice in a run (a run's stored replies count), so a re-ask of the
same prompt with another seed gets new samples. Token counts in its replies are estimates
(:func:`roska.llm.base.estimate_tokens`), cost is 0.
"""

from roska.llm.offline.design import (
    DESIGN_TAG,
    DESIGN_VERSION,
    Design,
    Fingerprint,
    TermChoice,
    parse_design,
    round_sig,
)
from roska.llm.offline.designer import MODEL_NAME, OfflineDesigner
from roska.llm.offline.drift import (
    ANCHORS,
    DEFAULT_DRIFT,
    DRIFT_LEVELS,
    DriftProfile,
    profile_for,
    resolve_drift,
    revise,
)
from roska.llm.offline.families import family_for, family_named
from roska.llm.offline.generic import GENERIC, generic_family
from roska.llm.offline.library import (
    FAMILIES,
    FRANKA_CABINET,
    HAND,
    HELPERS,
    LOCOMOTION,
    Family,
    OfflineDesignError,
    TermDef,
    TransformSpec,
)
from roska.llm.offline.render import describe, render_code
from roska.llm.offline.rules import (
    DOMINANCE_MIN_FACTOR,
    DOMINANCE_RATIO,
    FLAT_ATOL,
    FLAT_RTOL,
    RULES,
    ZERO_SCORE_TOL,
    Revision,
    Rule,
    apply_rules,
    is_flat,
    score_near_zero,
)
from roska.llm.offline.sampling import REWRITE_EMPHASIS, random_design
from roska.llm.offline.transforms import TRANSFORMS, Transform

__all__ = [
    "ANCHORS",
    "DEFAULT_DRIFT",
    "DESIGN_TAG",
    "DESIGN_VERSION",
    "DOMINANCE_MIN_FACTOR",
    "DOMINANCE_RATIO",
    "DRIFT_LEVELS",
    "FAMILIES",
    "FLAT_ATOL",
    "FLAT_RTOL",
    "FRANKA_CABINET",
    "GENERIC",
    "HAND",
    "HELPERS",
    "LOCOMOTION",
    "MODEL_NAME",
    "REWRITE_EMPHASIS",
    "RULES",
    "TRANSFORMS",
    "ZERO_SCORE_TOL",
    "Design",
    "DriftProfile",
    "Family",
    "Fingerprint",
    "OfflineDesignError",
    "OfflineDesigner",
    "Revision",
    "Rule",
    "TermChoice",
    "TermDef",
    "Transform",
    "TransformSpec",
    "apply_rules",
    "describe",
    "family_for",
    "family_named",
    "generic_family",
    "is_flat",
    "parse_design",
    "profile_for",
    "random_design",
    "render_code",
    "resolve_drift",
    "revise",
    "round_sig",
    "score_near_zero",
]
