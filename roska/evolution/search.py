"""Searches over the fusion ratio alpha of ROSKA's policy evolution, behind one interface.

A search proposes fusion ratios ``alpha`` in [0, 1] and asks a caller-supplied callback to score
them; it knows nothing about RL. For ROSKA the callback fuses ``theta_best`` with a fresh
``theta_0`` at ratio ``alpha`` (:mod:`roska.evolution.fusion`), trains the fused policy for a short
budget under the candidate reward and returns the task score together with the epochs and frames
it used, the trained policy state and, when known, the score's standard error (see
:class:`EvalResult`).

Three searches are provided (build them by name with :func:`make_search`):

* :class:`SCBO` (``"scbo"``): Short-Cut Bayesian Optimisation, a GP over alpha with expected
  improvement (the paper's ROSKA).
* :class:`UniformSearch` (``"uniform"``): evenly spaced alphas (the paper's ROSKA-U).
* :class:`FixedAlpha` (``"fixed"``): a single given alpha (Table 2's ROSKA-0%/50%/100%).

Every search returns a :class:`SearchResult` with all trials, so the total number of epochs and
frames spent by the search is exact (:attr:`SearchResult.total_epochs`).
"""

from __future__ import annotations

import math
import numbers
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
import torch
from botorch.acquisition import LogExpectedImprovement
from botorch.exceptions.errors import ModelFittingError
from botorch.fit import fit_gpytorch_mll
from botorch.models import SingleTaskGP
from botorch.models.transforms import Normalize, Standardize
from botorch.optim import optimize_acqf
from gpytorch.mlls import ExactMarginalLogLikelihood

from roska.config import ConfigError, MethodConfig
from roska.records import TrialRecord
from roska.torch_state import torch_threads

__all__ = [
    "SCBO",
    "AlphaSearch",
    "EvalResult",
    "Evaluate",
    "FixedAlpha",
    "SearchError",
    "SearchResult",
    "Trial",
    "UniformSearch",
    "make_search",
]

#: Two alphas closer than this are considered the same point (never evaluated twice by SC-BO).
MIN_DISTANCE = 1e-3

#: The smallest known noise variance given to SC-BO's GP, in score units squared (se = 1e-4): a
#: zero standard error would make ``K + D`` singular when two alphas are close.
MIN_NOISE_VARIANCE = 1e-8


class SearchError(RuntimeError):
    """Raised when a search cannot produce a result, e.g. every evaluation scored NaN/inf.

    Attributes:
        trials (list[Trial]): the trials evaluated before the failure, so that the caller can still
            account for the epochs and frames they consumed.
    """

    def __init__(self, message: str, trials: Sequence[Trial] = ()):
        super().__init__(message)
        self.trials = list(trials)


@dataclass
class EvalResult:
    """What an evaluation callback returns for one alpha.

    Attributes:
        score (float): the objective ``s(alpha)`` to maximise (higher is better). May be NaN or
            +-inf if training diverged; searches record it but never select it.
        epochs (int): training epochs spent on this evaluation (>= 0).
        frames (int): environment frames (steps summed over parallel envs) spent (>= 0).
        state (Any): the trained policy state for this alpha, opaque to the search; the search
            keeps only the best trial's state and drops the others.
        se (float): the standard error of ``score`` (its known observation noise, e.g. the
            standard error of the mean of the epochs or episodes it averages), a finite number
            >= 0; NaN (or None) when unknown. :class:`SCBO` fits its GP with these as fixed noise
            when every finite score has one, and infers one noise level otherwise.
    """

    score: float
    epochs: int
    frames: int
    state: Any = None
    se: float = math.nan


#: Evaluation callback: takes a fusion ratio alpha in [0, 1], returns its :class:`EvalResult`.
Evaluate = Callable[[float], EvalResult]


#: One evaluated alpha: the run-record type itself (:class:`roska.records.TrialRecord`), so a
#: search's trials are written and read back without a translation.
Trial = TrialRecord


def _json_float(x: float | None) -> float | None:
    return x if x is None or math.isfinite(x) else None


@dataclass
class SearchResult:
    """The outcome of a search.

    Attributes:
        best_alpha (float): alpha of the best trial (highest finite score; first one on ties).
        best_score (float): its score.
        best_state (Any): its trained policy state (as returned by the callback).
        trials (list[Trial]): every evaluation, in order.
        posterior (dict | None): the GP posterior of the score on a grid of alphas,
            ``{"alpha": [G floats], "mean": [G], "std": [G], "noise_std": float, "noise": str}``
            where ``std`` is the standard deviation of the latent function (without observation
            noise), all in score units, and ``noise`` says how the GP got its observation noise:
            ``"inferred"`` (one level fitted to the data; ``noise_std`` is its standard deviation)
            or ``"known"`` (the trials' standard errors; ``noise_std`` is the mean of the given
            standard errors of the finite-score trials); None for searches without a GP.
        overhead_s (list[float]): wall-clock seconds of each SC-BO proposal step (GP fit plus
            acquisition maximisation), one per trial chosen by the GP; empty for other searches.
    """

    best_alpha: float
    best_score: float
    best_state: Any
    trials: list[Trial]
    posterior: dict | None = None
    overhead_s: list[float] = field(default_factory=list)

    @property
    def total_epochs(self) -> int:
        """int: training epochs spent by all trials (exact sum)."""
        return sum(t.epochs for t in self.trials)

    @property
    def total_frames(self) -> int:
        """int: environment frames spent by all trials (exact sum)."""
        return sum(t.frames for t in self.trials)

    def to_dict(self) -> dict[str, Any]:
        """Returns a JSON-serialisable record of the search, without any policy state.

        Non-finite scores are written as None (JSON has no NaN/inf).
        """
        trials = []
        for t in self.trials:
            d = asdict(t)
            d["score"] = _json_float(t.score)
            d["acq_value"] = _json_float(t.acq_value)
            d["se"] = _json_float(t.se)
            trials.append(d)
        return {
            "best_alpha": self.best_alpha,
            "best_score": _json_float(self.best_score),
            "total_epochs": self.total_epochs,
            "total_frames": self.total_frames,
            "trials": trials,
            "posterior": None if self.posterior is None else dict(self.posterior),
            "overhead_s": list(self.overhead_s),
        }


@runtime_checkable
class AlphaSearch(Protocol):
    """A search over the fusion ratio alpha."""

    def run(self, evaluate: Evaluate) -> SearchResult:
        """Runs the search.

        Args:
            evaluate (Evaluate): callback scoring one alpha (see :class:`EvalResult`).

        Returns:
            SearchResult: the best alpha, its state and all trials.
        """
        ...


# --------------------------------------------------------------------------------------------
# Shared bookkeeping
# --------------------------------------------------------------------------------------------


def _check_unit(x: Any, name: str) -> float:
    """Returns ``x`` as a float, or raises ValueError if it is not a finite number in [0, 1]."""
    if isinstance(x, bool) or not isinstance(x, numbers.Real):
        raise ValueError(f"{name} must be a number in [0, 1], got {x!r}")
    value = float(x)
    if not math.isfinite(value) or not 0.0 <= value <= 1.0:
        raise ValueError(f"{name} must be a finite number in [0, 1], got {value!r}")
    return value


def _known(se: float | None) -> bool:
    """Whether ``se`` is a given standard error (not None/NaN; validated finite and >= 0)."""
    return se is not None and math.isfinite(se)


def _check_int(x: Any, name: str, minimum: int) -> int:
    if isinstance(x, bool) or not isinstance(x, numbers.Integral):
        raise ValueError(f"{name} must be an integer, got {x!r}")
    if x < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {x}")
    return int(x)


class _Recorder:
    """Calls the callback, validates its result, records trials and keeps only the best state."""

    def __init__(self, evaluate: Evaluate):
        if not callable(evaluate):
            raise TypeError(f"evaluate must be callable, got {type(evaluate).__name__}")
        self._evaluate = evaluate
        self.trials: list[Trial] = []
        self.best: Trial | None = None
        self.best_state: Any = None

    def __call__(self, alpha: float, kind: str, acq_value: float | None = None) -> Trial:
        res = self._evaluate(alpha)
        if not isinstance(res, EvalResult):
            raise SearchError(
                f"evaluate({alpha}) returned {type(res).__name__}, expected EvalResult", self.trials
            )
        try:
            score = float(res.score)
        except (TypeError, ValueError):
            raise SearchError(
                f"evaluate({alpha}) returned a non-numeric score {res.score!r}", self.trials
            ) from None
        for name in ("epochs", "frames"):
            v = getattr(res, name)
            if isinstance(v, bool) or not isinstance(v, numbers.Integral) or v < 0:
                raise SearchError(
                    f"evaluate({alpha}) returned {name}={v!r}, expected an integer >= 0",
                    self.trials,
                )
        se = res.se
        if se is None or (isinstance(se, numbers.Real) and math.isnan(se)):
            se = math.nan  # unknown
        elif (
            isinstance(se, bool)
            or not isinstance(se, numbers.Real)
            or not math.isfinite(se)
            or se < 0
        ):
            raise SearchError(
                f"evaluate({alpha}) returned se={se!r}, expected a finite number >= 0 or NaN "
                "(unknown)",
                self.trials,
            )
        trial = Trial(
            alpha=alpha,
            score=score,
            epochs=int(res.epochs),
            frames=int(res.frames),
            index=len(self.trials),
            kind=kind,
            acq_value=acq_value,
            se=float(se),
        )
        self.trials.append(trial)
        # Keep only the best state so far: the others are dropped here (the search holds no
        # reference to them), so memory stays bounded by one policy state whatever J is.
        if math.isfinite(score) and (self.best is None or score > self.best.score):
            self.best = trial
            self.best_state = res.state
        return trial

    def result(
        self, posterior: dict | None = None, overhead_s: Sequence[float] = ()
    ) -> SearchResult:
        if self.best is None:
            raise SearchError(
                f"all {len(self.trials)} evaluation(s) returned a non-finite score "
                f"({[t.score for t in self.trials]}); no alpha can be selected",
                self.trials,
            )
        return SearchResult(
            best_alpha=self.best.alpha,
            best_score=self.best.score,
            best_state=self.best_state,
            trials=list(self.trials),
            posterior=posterior,
            overhead_s=list(overhead_s),
        )


# --------------------------------------------------------------------------------------------
# Searches
# --------------------------------------------------------------------------------------------


class FixedAlpha:
    """A single evaluation at a given alpha (Table 2's ROSKA-0%, ROSKA-50%, ROSKA-100%).

    Args:
        alpha (float): the fusion ratio, a finite number in [0, 1].

    Raises:
        ValueError: if ``alpha`` is not a finite number in [0, 1].
    """

    def __init__(self, alpha: float):
        self.alpha = _check_unit(alpha, "alpha")

    def run(self, evaluate: Evaluate) -> SearchResult:
        """Evaluates ``alpha`` once; raises SearchError if its score is not finite."""
        rec = _Recorder(evaluate)
        rec(self.alpha, "fixed")
        return rec.result()

    def __repr__(self) -> str:
        return f"FixedAlpha(alpha={self.alpha})"


class UniformSearch:
    """Evaluates evenly spaced alphas ``i / (num_points - 1)``, i = 0..num_points-1 (ROSKA-U).

    The best alpha is the one with the highest observed (finite) score.

    Args:
        num_points (int): number of alphas, >= 2 (the paper uses 11: 0, 0.1, ..., 1).

    Raises:
        ValueError: if ``num_points`` is not an integer >= 2.
    """

    def __init__(self, num_points: int = 11):
        self.num_points = _check_int(num_points, "num_points", 2)

    @property
    def alphas(self) -> list[float]:
        """list[float]: the alphas evaluated, in order (endpoints exactly 0.0 and 1.0)."""
        n = self.num_points - 1
        return [i / n for i in range(n + 1)]

    def run(self, evaluate: Evaluate) -> SearchResult:
        """Evaluates every alpha of :attr:`alphas` in order; posterior is None."""
        rec = _Recorder(evaluate)
        for a in self.alphas:
            rec(a, "uniform")
        return rec.result()

    def __repr__(self) -> str:
        return f"UniformSearch(num_points={self.num_points})"


class SCBO:
    """Short-Cut Bayesian Optimisation of the fusion ratio (ROSKA Eq. 8-9).

    The caller defines the objective. For a candidate reward R, the paper's score is

        s(alpha) = V(I(R, theta_f(alpha), T_BO))                                      (Eq. 8)

    i.e. fuse ``theta_f(alpha) = alpha * theta_best + (1 - alpha) * theta_0`` (Eq. 7), improve it
    with T_BO PPO epochs under R (the "short cut": T_BO is much smaller than the full budget,
    relying on fused policies diverging early) and measure its task score V. That is the
    ``evaluate`` callback; this class only sees ``alpha -> (score, epochs, frames, state)``, and
    how V is computed (e.g. mean task score over the last epochs) is the caller's decision. SC-BO
    returns

        alpha_SC-BO = argmax_alpha s(alpha)                                           (Eq. 9)

    over the evaluated alphas: the best alpha is the trial with the **highest observed score**
    (not the maximiser of the GP mean, which was never trained), and its already trained state is
    returned so that training can continue from it.

    Procedure: evaluate ``initial_points``; then, until ``num_evaluations`` evaluations in all,
    fit a GP to the data ``D = {(alpha_i, s_i)}`` and evaluate the alpha maximising the expected
    improvement over the best observed score. The GP is a BoTorch ``SingleTaskGP`` (inputs
    normalised by ``Normalize(d=1)`` on the bounds [0, 1], outcomes standardised by
    ``Standardize(m=1)``), fitted by maximising the marginal likelihood with ``fit_gpytorch_mll``.
    Its observation model is

        y_i = f(alpha_i) + eps_i,    eps_i ~ N(0, sigma_i^2) independent,

    with the noise chosen as follows:

    * **known noise**: when every finite-score trial so far came with a standard error
      (:attr:`EvalResult.se`), ``sigma_i = se_i`` is given (BoTorch's ``train_Yvar = se**2``, a
      fixed-noise likelihood) and only the kernel and mean are fitted;
    * **inferred noise**: otherwise (any finite-score trial with an unknown se), one level
      ``sigma_i = sigma`` for all trials is fitted with the rest (RL scores are noisy).

    In the standardised units of the GP (``z_i = (y_i - m_y) / s_y``, ``m_y`` and ``s_y`` the
    sample mean and standard deviation (n - 1; 1 if below 1e-8) of the scores fed to the GP; noise
    variances ``sigma_i^2 / s_y^2``) the prior is ``f ~ GP(c, k)`` with a constant mean ``c`` and
    BoTorch's default RBF kernel
    ``k(a, a') = exp(-(a - a')^2 / (2 l^2))`` of lengthscale ``l`` (alphas already lie in [0, 1]).
    With ``K = [k(alpha_i, alpha_j)]``, ``D = diag(sigma_i^2 / s_y^2)``, ``k_a = [k(a, alpha_i)]``
    the posterior of the latent ``f(a)`` (without the observation noise) is

        mean(a) = m_y + s_y * (c + k_a^T (K + D)^-1 (z - c 1))
        var(a)  = s_y^2 * (k(a, a) - k_a^T (K + D)^-1 k_a)

    and ``l``, ``c`` (and ``sigma`` when inferred) maximise the marginal likelihood
    ``log N(z; c 1, K + D)`` plus BoTorch's default priors. The
    acquisition is ``LogExpectedImprovement`` (numerically robust EI), maximised by
    ``optimize_acqf`` over [0, 1] with ``num_restarts`` L-BFGS-B restarts from ``raw_samples``
    quasi-random points. An alpha within ``1e-3`` of an evaluated one is never evaluated again: if
    the optimum collides, the unevaluated point of the ``grid_size``-point grid with the highest
    log-EI is taken instead (and if the grid is exhausted, the midpoint of the widest gap).

    Non-finite scores (a diverged training) are recorded as trials but the GP is fed a finite
    penalty instead (the lowest finite score observed so far), and they are never selected. With
    known noise such a trial is given the largest noise variance of the finite-score trials (its
    own se, if any, measures nothing real), so the penalty is trusted no more than the least
    certain real score. Given variances below :data:`MIN_NOISE_VARIANCE` (score units squared) are
    raised to it: an se of 0 (e.g. every validation episode scoring the same) would make the GP
    interpolate that score exactly, and ``K + D`` is then singular whenever two alphas are close
    (gpytorch itself raises standardised noise below 1e-6 to 1e-6, without a warning here). If no
    finite score has been observed when a GP must be fitted or at the end, SearchError is raised.

    Memory: only the best trial's ``state`` is kept; the states of worse trials are dropped as soon
    as they are returned, so at most two policy states are alive at a time.

    Determinism: each proposal step seeds torch with a seed derived from ``(seed, step)`` inside a
    local ``torch.random.fork_rng()``, so the same seed and the same scores give the same trials,
    and the global RNG (used by the callback's training) is left untouched.

    Args:
        initial_points (Sequence[float]): the initial design, finite alphas in [0, 1], pairwise at
            least 1e-3 apart, at least one. Default: the paper's (0, 0.2, 0.4, 0.6, 0.8, 1).
        num_evaluations (int): J, the total number of evaluations including the initial points
            (paper: 12); must be >= len(initial_points).
        seed (int): seed of the acquisition optimisation (and of any GP fit retries).
        grid_size (int): number of evenly spaced alphas of the posterior grid (and of the fallback
            grid), >= 2.
        num_restarts (int): restarts of the acquisition optimiser.
        raw_samples (int): quasi-random samples used to choose the restarts' starting points.
        num_threads (int | None): torch intra-op threads during the GP fit and the acquisition
            (the previous setting is restored before ``evaluate`` is called). The GP has at most
            ``num_evaluations`` points, too small to gain from threads, and on a busy CPU (e.g.
            environment workers on every core) several spinning threads made each proposal about
            10x slower (~1 s instead of ~0.1 s) in our measurements, hence the default of 1.
            None leaves torch's setting alone.

    Raises:
        ValueError: on invalid arguments (messages say which).
    """

    def __init__(
        self,
        initial_points: Sequence[float] = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0),
        num_evaluations: int = 12,
        seed: int = 0,
        grid_size: int = 101,
        num_restarts: int = 4,
        raw_samples: int = 64,
        num_threads: int | None = 1,
    ):
        if isinstance(initial_points, (str, bytes)) or not isinstance(initial_points, Sequence):
            raise ValueError(f"initial_points must be a sequence of floats, got {initial_points!r}")
        points = [_check_unit(p, f"initial_points[{i}]") for i, p in enumerate(initial_points)]
        if not points:
            raise ValueError("initial_points must contain at least one alpha")
        for i in range(len(points)):
            for j in range(i):
                if abs(points[i] - points[j]) < MIN_DISTANCE:
                    raise ValueError(
                        f"initial_points contains duplicates: initial_points[{j}]={points[j]} and "
                        f"initial_points[{i}]={points[i]} are less than {MIN_DISTANCE} apart"
                    )
        self.initial_points = tuple(points)
        self.num_evaluations = _check_int(num_evaluations, "num_evaluations", 1)
        if self.num_evaluations < len(points):
            raise ValueError(
                f"num_evaluations ({self.num_evaluations}) must be >= the number of initial "
                f"points ({len(points)})"
            )
        self.seed = _check_int(seed, "seed", 0)
        self.grid_size = _check_int(grid_size, "grid_size", 2)
        self.num_restarts = _check_int(num_restarts, "num_restarts", 1)
        self.raw_samples = _check_int(raw_samples, "raw_samples", 1)
        self.num_threads = (
            None if num_threads is None else _check_int(num_threads, "num_threads", 1)
        )

    def __repr__(self) -> str:
        return (
            f"SCBO(initial_points={self.initial_points}, num_evaluations={self.num_evaluations}, "
            f"seed={self.seed}, grid_size={self.grid_size}, num_restarts={self.num_restarts}, "
            f"raw_samples={self.raw_samples}, num_threads={self.num_threads})"
        )

    # -- GP ------------------------------------------------------------------------------------

    @staticmethod
    def _train_data(
        trials: Sequence[Trial],
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor | None]:
        """The GP's training data from the trials so far.

        Args:
            trials (Sequence[Trial]): the trials, at least one with a finite score.

        Returns:
            tuple[torch.Tensor, torch.Tensor, torch.Tensor | None]: ``(X, Y, Yvar)``, each of
            shape (n, 1) and float64: the alphas, the scores with non-finite ones replaced by the
            lowest finite score, and the known noise variances ``max(se_i^2,
            MIN_NOISE_VARIANCE)`` with a non-finite score's replaced by the largest of the others;
            ``Yvar`` is None (noise to infer) unless every finite-score trial has a known se.

        Raises:
            SearchError: no trial has a finite score.
        """
        scores = [t.score for t in trials]
        finite = [s for s in scores if math.isfinite(s)]
        if not finite:
            raise SearchError(
                f"all {len(trials)} evaluation(s) so far returned a non-finite score; "
                "cannot fit a GP",
                trials,
            )
        penalty = min(finite)
        y = [s if math.isfinite(s) else penalty for s in scores]
        X = torch.tensor([[t.alpha] for t in trials], dtype=torch.float64)
        Y = torch.tensor(y, dtype=torch.float64).unsqueeze(-1)
        real = [t for t in trials if math.isfinite(t.score)]
        if not all(_known(t.se) for t in real):
            return X, Y, None
        variances = [max(t.se**2, MIN_NOISE_VARIANCE) for t in real]
        worst = max(variances)
        var = [max(t.se**2, MIN_NOISE_VARIANCE) if math.isfinite(t.score) else worst
               for t in trials]
        return X, Y, torch.tensor(var, dtype=torch.float64).unsqueeze(-1)

    @staticmethod
    def _fit_gp(X: torch.Tensor, Y: torch.Tensor, Yvar: torch.Tensor | None = None) -> SingleTaskGP:
        """Fits the GP of the class docstring: inferred noise if ``Yvar`` is None, else known."""
        bounds = torch.tensor([[0.0], [1.0]], dtype=torch.float64)
        with warnings.catch_warnings():
            # Trials that all scored the same (a hand that never reaches a goal: all 0) make
            # BoTorch warn, at every trial, that the outcomes are not standardised; the GP is
            # then flat, which is what such scores say. Not worth a line per trial.
            warnings.filterwarnings(
                "ignore", message=r"Data \(outcome observations\) is not standardized"
            )
            # gpytorch's own floor on a fixed noise (1e-6 in standardised units, float64) is
            # intended here (see MIN_NOISE_VARIANCE), not worth a warning per trial either.
            warnings.filterwarnings("ignore", message=r"Very small noise values detected")
            model = SingleTaskGP(
                X,
                Y,
                train_Yvar=Yvar,
                input_transform=Normalize(d=1, bounds=bounds),
                outcome_transform=Standardize(m=1),
            )
            mll = ExactMarginalLogLikelihood(model.likelihood, model)
            try:
                fit_gpytorch_mll(mll)
            except ModelFittingError as e:  # keep the prior hyperparameters, not abort the run
                warnings.warn(
                    f"SC-BO: GP fit failed ({e}); using the default hyperparameters", stacklevel=3
                )
        model.eval()
        return model

    def _grid(self) -> torch.Tensor:
        return torch.linspace(0.0, 1.0, self.grid_size, dtype=torch.float64).unsqueeze(-1)

    def _posterior(self, model: SingleTaskGP, trials: Sequence[Trial]) -> dict[str, Any]:
        """The posterior record of :attr:`SearchResult.posterior` for a GP fitted on ``trials``.

        ``noise_std`` is, with known noise, the mean of the finite-score trials' given standard
        errors (as given, before the floor); with inferred noise, the fitted noise's standard
        deviation in score units.
        """
        grid = self._grid()
        real_se = [t.se for t in trials if math.isfinite(t.score)]
        known = bool(real_se) and all(_known(se) for se in real_se)
        with torch.no_grad():
            post = model.posterior(grid)
            mean = post.mean.squeeze(-1)
            std = post.variance.clamp_min(0.0).sqrt().squeeze(-1)
            if known:
                noise_std = float(np.mean(real_se))
            else:
                standardize = model.outcome_transform
                assert isinstance(standardize, Standardize)  # as built by _fit_gp
                stdvs: torch.Tensor = standardize.stdvs
                noise = model.likelihood.noise.reshape(-1)[0]
                noise_std = float(noise.sqrt() * stdvs.reshape(-1)[0])
        return {
            "alpha": grid.squeeze(-1).tolist(),
            "mean": mean.tolist(),
            "std": std.tolist(),
            "noise_std": noise_std,
            "noise": "known" if known else "inferred",
        }

    def _step_seed(self, step: int) -> int:
        return int(np.random.SeedSequence([self.seed, step]).generate_state(1)[0])

    def _propose(self, trials: Sequence[Trial], step: int) -> tuple[float, str, float | None]:
        """Fits the GP and returns (alpha, kind, log-EI value) of the next alpha to evaluate."""
        X, Y, Yvar = self._train_data(trials)
        evaluated = X.squeeze(-1)
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(self._step_seed(step))
            model = self._fit_gp(X, Y, Yvar)
            acq = LogExpectedImprovement(model, best_f=Y.max())
            bounds = torch.tensor([[0.0], [1.0]], dtype=torch.float64)
            cand, value = optimize_acqf(
                acq,
                bounds=bounds,
                q=1,
                num_restarts=self.num_restarts,
                raw_samples=self.raw_samples,
            )
            alpha = float(cand.reshape(-1)[0].clamp(0.0, 1.0))
            assert value is not None  # optimize_acqf returns the acquisition value
            if (evaluated - alpha).abs().min() >= MIN_DISTANCE:
                return alpha, "acquisition", float(value.reshape(-1)[0])
            # The optimum is (numerically) an evaluated alpha: take the best unevaluated grid point.
            grid = self._grid()
            free = (grid - evaluated.unsqueeze(0)).abs().min(dim=-1).values >= MIN_DISTANCE
            if bool(free.any()):
                with torch.no_grad():
                    values = acq(grid.unsqueeze(-2))  # (G, 1, 1) -> (G,)
                values = values.masked_fill(~free, -math.inf)
                i = int(values.argmax())
                return float(grid[i, 0]), "grid", float(values[i])
        # The grid is exhausted: bisect the widest gap between evaluated alphas (or the borders).
        pts = sorted({0.0, 1.0, *evaluated.tolist()})
        gaps = [(pts[k + 1] - pts[k], k) for k in range(len(pts) - 1)]
        width, k = max(gaps)
        if width < 2 * MIN_DISTANCE:
            raise SearchError(
                f"no alpha at least {MIN_DISTANCE} away from the {len(trials)} evaluated ones",
                trials,
            )
        # The midpoint is width/2 >= MIN_DISTANCE from both ends and every other evaluated alpha
        # lies outside the gap, so it is a new point.
        return (pts[k] + pts[k + 1]) / 2, "gap", None

    # -- search --------------------------------------------------------------------------------

    def run(self, evaluate: Evaluate) -> SearchResult:
        """Runs SC-BO (see the class docstring).

        Args:
            evaluate (Evaluate): callback scoring one alpha.

        Returns:
            SearchResult: best trial's alpha, score and state; all ``num_evaluations`` trials; the
            GP posterior (fitted on all trials) on ``grid_size`` alphas; the time of each proposal.

        Raises:
            SearchError: if no evaluation returned a finite score, or the callback returned
                something other than an :class:`EvalResult` with integer epochs/frames >= 0 and
                an se that is NaN/None or a finite number >= 0.
        """
        rec = _Recorder(evaluate)
        for a in self.initial_points:
            rec(a, "initial")
        overhead: list[float] = []
        step = 0
        while len(rec.trials) < self.num_evaluations:
            t0 = time.perf_counter()
            with torch_threads(self.num_threads):
                alpha, kind, value = self._propose(rec.trials, step)
            overhead.append(time.perf_counter() - t0)
            rec(alpha, kind, value)
            step += 1
        # The record of the final GP (all data), for the plots.
        X, Y, Yvar = self._train_data(rec.trials)
        with torch_threads(self.num_threads), torch.random.fork_rng(devices=[]):
            torch.manual_seed(self._step_seed(step))
            posterior = self._posterior(self._fit_gp(X, Y, Yvar), rec.trials)
        return rec.result(posterior=posterior, overhead_s=overhead)


_SEARCHES: dict[str, Callable[..., AlphaSearch]] = {
    "scbo": SCBO,
    "uniform": UniformSearch,
    "fixed": FixedAlpha,
}


def make_search(name: str, **kwargs: Any) -> AlphaSearch:
    """Builds a search by name.

    Args:
        name (str): ``"scbo"`` (:class:`SCBO`), ``"uniform"`` (:class:`UniformSearch`) or
            ``"fixed"`` (:class:`FixedAlpha`, requires ``alpha=``).
        **kwargs: passed to the class's constructor.

    Returns:
        AlphaSearch: the search.

    Raises:
        ValueError: if ``name`` is unknown (the message lists the valid names), or on invalid
            arguments.
    """
    try:
        cls = _SEARCHES[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown search {name!r}; valid names: {sorted(_SEARCHES)}") from None
    return cls(**kwargs)


def search_for(method: MethodConfig, seed: int) -> AlphaSearch:
    """The alpha search of a method row (``method.search`` and its keys), seeded by ``seed``.

    Raises:
        ConfigError: the row has no alpha search (``search: none``).
    """
    kwargs: dict[str, dict[str, Any]] = {
        "scbo": {"initial_points": tuple(method.initial_points),
                 "num_evaluations": method.bo_evaluations, "seed": seed},
        "uniform": {"num_points": method.uniform_points},
        "fixed": {"alpha": method.alpha},
    }
    if method.search not in kwargs:
        raise ConfigError(f"method.search: {method.search!r} has no alpha search")
    return make_search(method.search, **kwargs[method.search])
