"""Tests of roska.evolution.search: SC-BO, uniform search and fixed alpha, on synthetic objectives."""

import gc
import json
import math
import warnings
import weakref

import numpy as np
import pytest
import torch

import roska.evolution.search as search_module
from roska.evolution.search import (
    MIN_NOISE_VARIANCE,
    SCBO,
    AlphaSearch,
    EvalResult,
    FixedAlpha,
    SearchError,
    SearchResult,
    Trial,
    UniformSearch,
    make_search,
)
from roska.records import TrialRecord

# --------------------------------------------------------------------------------------------
# Synthetic objectives
# --------------------------------------------------------------------------------------------


def objective(case: int):
    """A smooth 1-D objective on [0, 1] and its maximiser, drawn from a seeded family.

    f(x) = exp(-(x-c)^2 / 2w^2) + h2 exp(-(x-c2)^2 / 2w2^2) + slope x, rescaled so that
    min f = 0 and max f = 1 on [0, 1]; c, c2 ~ U(0, 1), w ~ U(0.08, 0.3), w2 ~ U(0.05, 0.2),
    h2 ~ U(0, 0.5), slope ~ U(-0.2, 0.2): a main bump anywhere in [0, 1] (possibly at a border),
    a distractor bump and a trend. The maximiser x* is found on a 1e5-point grid.
    """
    r = np.random.default_rng(1000 + case)
    c, w = r.uniform(0, 1), r.uniform(0.08, 0.3)
    c2, w2, h2 = r.uniform(0, 1), r.uniform(0.05, 0.2), r.uniform(0, 0.5)
    slope = r.uniform(-0.2, 0.2)

    def raw(x):
        return (
            np.exp(-((x - c) ** 2) / (2 * w * w))
            + h2 * np.exp(-((x - c2) ** 2) / (2 * w2 * w2))
            + slope * x
        )

    xs = np.linspace(0.0, 1.0, 100_001)
    v = raw(xs)
    lo, hi = v.min(), v.max()
    return (lambda x: float((raw(x) - lo) / (hi - lo))), float(xs[v.argmax()])


def noisy(f, noise: float, seed: int, epochs: int = 1, frames: int = 1):
    """Evaluation callback: f(alpha) + N(0, noise^2), from its own seeded generator."""
    r = np.random.default_rng(seed)

    def evaluate(alpha):
        return EvalResult(
            score=f(alpha) + noise * r.standard_normal(), epochs=epochs, frames=frames
        )

    return evaluate


def compare(cases, noise: float):
    """Runs SC-BO (J=12, default initial points) and 12-point uniform search on each case.

    Returns:
        dict[str, tuple[float, float]]: per method, (mean |best_alpha - x*|, mean regret
        f(x*) - f(best_alpha)).
    """
    out = {"scbo": ([], []), "uniform": ([], [])}
    for case in cases:
        f, x_star = objective(case)
        for name, search in (("scbo", SCBO(seed=case)), ("uniform", UniformSearch(12))):
            res = search.run(noisy(f, noise, seed=50_000 + case))
            assert len(res.trials) == 12
            out[name][0].append(abs(res.best_alpha - x_star))
            out[name][1].append(1.0 - f(res.best_alpha))
    return {k: (float(np.mean(d)), float(np.mean(g))) for k, (d, g) in out.items()}


@pytest.mark.e2e
def test_scbo_beats_uniform_on_noisy_objectives():
    """SC-BO lands nearer the maximiser than uniform search with the same 12 evaluations.

    20 objectives of the family of :func:`objective` (cases 0-19, score range 1), Gaussian noise
    std 0.05, SC-BO seed = case. Measured (this exact test, CPU, botorch 0.18.1):

        SC-BO   mean |alpha - x*| = 0.0163, mean regret = 0.0064
        uniform mean |alpha - x*| = 0.0377, mean regret = 0.0343

    On other blocks of 20 cases (20-39, 40-59, 60-79) the SC-BO/uniform ratios were 0.49-0.62
    for the distance and 0.29-0.49 for the regret (0.43 and 0.19 here); the thresholds below
    (0.8 and 0.7) leave a margin over the worst block.
    """
    m = compare(range(20), noise=0.05)
    (d_bo, g_bo), (d_u, g_u) = m["scbo"], m["uniform"]
    assert d_bo < 0.8 * d_u, m
    assert g_bo < 0.7 * g_u, m


@pytest.mark.slow
def test_scbo_beats_uniform_high_noise():
    """As above with 40 cases (0-39) and noise std 0.1 (10% of the score range). Measured:

    SC-BO mean |alpha - x*| = 0.0287, mean regret = 0.0219; uniform 0.0466 and 0.0422.
    """
    m = compare(range(40), noise=0.1)
    (d_bo, g_bo), (d_u, g_u) = m["scbo"], m["uniform"]
    assert d_bo < 0.8 * d_u, m
    assert g_bo < 0.8 * g_u, m


# --------------------------------------------------------------------------------------------
# SC-BO mechanics (small budgets to stay fast)
# --------------------------------------------------------------------------------------------

SMALL = {"initial_points": (0.0, 0.5, 1.0), "num_evaluations": 6, "grid_size": 21}


def _quadratic(alpha):
    return 1.0 - (alpha - 0.3) ** 2


def test_scbo_deterministic_and_leaves_global_rng_alone():
    f, _ = objective(3)
    torch.manual_seed(123)
    rng_before, threads_before = torch.get_rng_state(), torch.get_num_threads()
    a = SCBO(seed=7, **SMALL).run(noisy(f, 0.05, seed=1))
    assert torch.equal(torch.get_rng_state(), rng_before)
    assert torch.get_num_threads() == threads_before
    b = SCBO(seed=7, **SMALL).run(noisy(f, 0.05, seed=1))
    assert a.trials == b.trials
    assert a.posterior == b.posterior
    assert (a.best_alpha, a.best_score) == (b.best_alpha, b.best_score)


def test_scbo_trials_and_budget_accounting():
    epochs = iter(range(10, 100))

    def evaluate(alpha):
        e = next(epochs)
        return EvalResult(score=_quadratic(alpha), epochs=e, frames=e * 4096 + 1)

    res = SCBO(**SMALL).run(evaluate)
    assert len(res.trials) == 6
    assert [t.index for t in res.trials] == list(range(6))
    assert [t.alpha for t in res.trials[:3]] == [0.0, 0.5, 1.0]
    assert [t.kind for t in res.trials[:3]] == ["initial"] * 3
    assert all(t.kind in ("acquisition", "grid", "gap") for t in res.trials[3:])
    assert all(0.0 <= t.alpha <= 1.0 for t in res.trials)
    assert [t.epochs for t in res.trials] == list(range(10, 16))
    assert res.total_epochs == sum(range(10, 16))
    assert res.total_frames == sum(e * 4096 + 1 for e in range(10, 16))
    assert len(res.overhead_s) == 3 and all(s >= 0 for s in res.overhead_s)
    best = max(res.trials, key=lambda t: t.score)
    assert (res.best_alpha, res.best_score) == (best.alpha, best.score)
    assert abs(res.best_alpha - 0.3) < 0.1  # noise-free quadratic: EI homes in on 0.3


def test_scbo_initial_points_only():
    res = SCBO(initial_points=(0.1, 0.9), num_evaluations=2, grid_size=11).run(
        lambda a: EvalResult(score=a, epochs=1, frames=2)
    )
    assert [t.alpha for t in res.trials] == [0.1, 0.9]
    assert res.best_alpha == 0.9 and res.overhead_s == []
    assert len(res.posterior["mean"]) == 11


def test_scbo_never_reevaluates():
    # Noise-free with many evaluations: EI concentrates at the maximiser, so proposals collide.
    res = SCBO(initial_points=(0.0, 0.5, 1.0), num_evaluations=16, grid_size=51).run(
        lambda a: EvalResult(score=_quadratic(a), epochs=1, frames=1)
    )
    alphas = [t.alpha for t in res.trials]
    assert len(alphas) == 16
    gaps = [abs(x - y) for i, x in enumerate(alphas) for y in alphas[:i]]
    assert min(gaps) >= 1e-3


def test_scbo_collision_falls_back_to_grid_then_gap(monkeypatch):
    # An acquisition optimiser that always proposes an already-evaluated alpha.
    def colliding(acq, bounds, q, **kwargs):
        return torch.zeros(1, 1, dtype=torch.float64), torch.zeros((), dtype=torch.float64)

    monkeypatch.setattr(search_module, "optimize_acqf", colliding)
    res = SCBO(initial_points=(0.0, 1.0), num_evaluations=5, grid_size=3).run(
        lambda a: EvalResult(score=-((a - 0.6) ** 2), epochs=1, frames=1)
    )
    kinds = [t.kind for t in res.trials]
    alphas = [t.alpha for t in res.trials]
    # grid {0, 0.5, 1}: 0.5 is the only free grid point, then the grid is exhausted
    assert kinds == ["initial", "initial", "grid", "gap", "gap"]
    assert alphas[2] == 0.5
    assert alphas[3] in (0.25, 0.75) and alphas[4] not in alphas[:4]
    assert all(abs(x - y) >= 1e-3 for i, x in enumerate(alphas) for y in alphas[:i])
    assert res.trials[2].acq_value is not None and math.isfinite(res.trials[2].acq_value)


def test_scbo_posterior():
    res = SCBO(initial_points=(0.0, 0.25, 0.5, 0.75, 1.0), num_evaluations=8, grid_size=41).run(
        lambda a: EvalResult(score=math.sin(3 * a), epochs=1, frames=1)
    )
    post = res.posterior
    assert set(post) >= {"alpha", "mean", "std"}
    alpha, mean, std = (np.asarray(post[k]) for k in ("alpha", "mean", "std"))
    assert alpha.shape == mean.shape == std.shape == (41,)
    np.testing.assert_allclose(alpha, np.linspace(0, 1, 41), atol=1e-12)
    assert np.isfinite(mean).all() and np.isfinite(std).all() and (std >= 0).all()
    assert math.isfinite(post["noise_std"]) and post["noise_std"] >= 0
    # the GP of a noise-free smooth function is close to it, in score units
    assert np.abs(mean - np.sin(3 * alpha)).max() < 0.05


class _State:
    """A stand-in for a policy state that can be tracked with a weak reference."""

    def __init__(self, alpha):
        self.alpha = alpha


def test_scbo_keeps_only_best_state():
    refs, alive_during = [], []

    def evaluate(alpha):
        s = _State(alpha)
        refs.append(weakref.ref(s))
        gc.collect()
        alive_during.append(sum(r() is not None for r in refs))
        return EvalResult(score=_quadratic(alpha), epochs=1, frames=1, state=s)

    res = SCBO(**SMALL).run(evaluate)
    gc.collect()
    assert isinstance(res.best_state, _State) and res.best_state.alpha == res.best_alpha
    alive = [r() for r in refs if r() is not None]
    assert alive == [res.best_state]
    assert max(alive_during) <= 2  # the new state and the best so far


def test_scbo_non_finite_scores():
    # Training "diverges" for alpha > 0.7 (NaN) and at alpha = 0 (-inf); the true maximum, at
    # alpha = 0.9, is never observed: the best is the best finite score.
    def evaluate(alpha):
        if alpha > 0.7:
            return EvalResult(score=math.nan, epochs=2, frames=3)
        if alpha == 0.0:
            return EvalResult(score=-math.inf, epochs=2, frames=3)
        return EvalResult(score=1.0 - (alpha - 0.9) ** 2, epochs=2, frames=3)

    res = SCBO(initial_points=(0.0, 0.2, 0.4, 0.6, 0.8, 1.0), num_evaluations=9, grid_size=21).run(
        evaluate
    )
    scores = [t.score for t in res.trials]
    assert math.isnan(scores[4]) and math.isnan(scores[5]) and scores[0] == -math.inf
    assert len(res.trials) == 9 and res.total_epochs == 18
    assert math.isfinite(res.best_score) and 0.0 < res.best_alpha <= 0.7
    assert res.best_score == max(s for s in scores if math.isfinite(s))
    assert all(np.isfinite(res.posterior[k]).all() for k in ("mean", "std"))
    json.dumps(res.to_dict(), allow_nan=False)


def test_all_non_finite_raise():
    def diverge(alpha):
        return EvalResult(score=math.nan, epochs=5, frames=7)

    with pytest.raises(SearchError, match="non-finite") as e:
        SCBO(**SMALL).run(diverge)
    assert len(e.value.trials) == 3  # raised before any GP step, the budget is still known
    assert sum(t.epochs for t in e.value.trials) == 15
    with pytest.raises(SearchError, match="non-finite") as e:
        UniformSearch(4).run(diverge)
    assert len(e.value.trials) == 4
    with pytest.raises(SearchError, match="non-finite"):
        FixedAlpha(0.5).run(diverge)


def test_bad_callback_results():
    with pytest.raises(SearchError, match="EvalResult"):
        FixedAlpha(0.5).run(lambda a: 1.0)
    with pytest.raises(SearchError, match="epochs"):
        FixedAlpha(0.5).run(lambda a: EvalResult(score=1.0, epochs=-1, frames=0))
    with pytest.raises(SearchError, match="frames"):
        FixedAlpha(0.5).run(lambda a: EvalResult(score=1.0, epochs=1, frames=2.5))
    with pytest.raises(SearchError, match="score"):
        FixedAlpha(0.5).run(lambda a: EvalResult(score="good", epochs=1, frames=1))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"num_evaluations": 5}, "num_evaluations"),
        ({"num_evaluations": 0}, "num_evaluations"),
        ({"num_evaluations": 12.0}, "num_evaluations"),
        ({"initial_points": ()}, "at least one"),
        ({"initial_points": (0.0, 1.5)}, r"initial_points\[1\]"),
        ({"initial_points": (-0.1, 0.5)}, r"initial_points\[0\]"),
        ({"initial_points": (0.0, math.nan)}, r"initial_points\[1\]"),
        ({"initial_points": (0.2, 0.5, 0.2)}, "duplicates"),
        ({"initial_points": (0.2, 0.2005)}, "duplicates"),
        ({"initial_points": 0.5}, "sequence"),
        ({"grid_size": 1}, "grid_size"),
        ({"seed": -1}, "seed"),
        ({"num_restarts": 0}, "num_restarts"),
        ({"num_threads": 0}, "num_threads"),
    ],
)
def test_scbo_bad_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SCBO(**kwargs)


# --------------------------------------------------------------------------------------------
# Uniform search, fixed alpha, factory, record
# --------------------------------------------------------------------------------------------


def test_uniform_search():
    seen = []

    def evaluate(alpha):
        seen.append(alpha)
        return EvalResult(score=-abs(alpha - 0.33), epochs=3, frames=10, state=("s", alpha))

    res = UniformSearch().run(evaluate)
    assert seen == [i / 10 for i in range(11)] and seen[0] == 0.0 and seen[-1] == 1.0
    assert res.best_alpha == 0.3 and res.best_state == ("s", 0.3)
    assert res.posterior is None and res.overhead_s == []
    assert res.total_epochs == 33 and res.total_frames == 110
    assert [t.kind for t in res.trials] == ["uniform"] * 11


def test_uniform_ties_take_first():
    res = UniformSearch(3).run(lambda a: EvalResult(score=1.0, epochs=1, frames=1, state=a))
    assert res.best_alpha == 0.0 and res.best_state == 0.0


def test_fixed_alpha():
    res = FixedAlpha(0.5).run(
        lambda a: EvalResult(score=2.0 * a, epochs=200, frames=800, state="p")
    )
    assert [(t.alpha, t.score, t.kind) for t in res.trials] == [(0.5, 1.0, "fixed")]
    assert (res.best_alpha, res.best_score, res.best_state) == (0.5, 1.0, "p")
    assert res.total_epochs == 200 and res.total_frames == 800 and res.posterior is None


@pytest.mark.parametrize("alpha", [-0.5, 1.2, math.inf, "0.5", None])
def test_fixed_alpha_bad(alpha):
    with pytest.raises(ValueError, match="alpha"):
        FixedAlpha(alpha)


def test_uniform_bad():
    with pytest.raises(ValueError, match="num_points"):
        UniformSearch(1)


def test_make_search():
    s = make_search("scbo", num_evaluations=8, seed=3)
    assert isinstance(s, SCBO) and s.num_evaluations == 8 and s.seed == 3
    assert isinstance(make_search("uniform", num_points=5), UniformSearch)
    f = make_search("fixed", alpha=1.0)
    assert isinstance(f, FixedAlpha) and f.alpha == 1.0
    for search in (s, f, UniformSearch()):
        assert isinstance(search, AlphaSearch)
    with pytest.raises(ValueError, match=r"'bo'.*fixed.*scbo.*uniform"):
        make_search("bo")


def test_to_dict_json_without_state():
    res = SCBO(**SMALL).run(
        lambda a: EvalResult(score=_quadratic(a), epochs=2, frames=5, state=object())
    )
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert d["best_alpha"] == res.best_alpha and d["total_epochs"] == 12 and d["total_frames"] == 30
    assert len(d["trials"]) == 6 and "state" not in d and "best_state" not in d
    assert d["trials"][0] == {
        "alpha": 0.0,
        "score": _quadratic(0.0),
        "epochs": 2,
        "frames": 5,
        "index": 0,
        "kind": "initial",
        "acq_value": None,
        "se": None,
    }
    assert len(d["posterior"]["mean"]) == 21
    manual = SearchResult(
        best_alpha=0.5,
        best_score=1.0,
        best_state=object(),
        trials=[Trial(0.5, 1.0, 1, 1), Trial(0.7, math.nan, 1, 1, index=1)],
        posterior=None,
    )
    d = json.loads(json.dumps(manual.to_dict(), allow_nan=False))
    assert d["trials"][1]["score"] is None and d["posterior"] is None


# --------------------------------------------------------------------------------------------
# SC-BO with known observation noise (EvalResult.se)
# --------------------------------------------------------------------------------------------


def _table(alphas, scores, ses):
    """An evaluation callback returning the tabulated score and standard error of each alpha."""
    data = {a: (y, se) for a, y, se in zip(alphas, scores, ses, strict=True)}
    return lambda a: EvalResult(score=data[a][0], epochs=1, frames=1, se=data[a][1])


def _fitted_models(monkeypatch):
    """Records every GP SC-BO fits (the last one is the posterior's), in order."""
    models = []
    fit = SCBO._fit_gp

    def spy(X, Y, Yvar=None):
        models.append(fit(X, Y, Yvar))
        return models[-1]

    monkeypatch.setattr(SCBO, "_fit_gp", staticmethod(spy))
    return models


def _hand_posterior(alphas, scores, ses, grid, lengthscale, constant, outputscale=1.0):
    """The GP posterior of the latent function, by hand (numpy), in score units.

    Standardise the scores (z = (y - m) / s, s the n-1 sample std), noise variances se^2 / s^2;
    RBF kernel k(a, b) = outputscale * exp(-(a - b)^2 / (2 l^2)) on alphas in [0, 1] (the
    Normalize bounds are [0, 1]: the identity); constant prior mean c:

        mean = m + s (c + k_*^T (K + D)^-1 (z - c)),  var = s^2 (k(a, a) - k_*^T (K + D)^-1 k_*)
    """
    a, y, g = (np.asarray(v, dtype=np.float64) for v in (alphas, scores, grid))
    m, s = y.mean(), y.std(ddof=1)
    z = (y - m) / s

    def k(u, v):
        return outputscale * np.exp(-((u[:, None] - v[None, :]) ** 2) / (2 * lengthscale**2))

    K = k(a, a) + np.diag(np.asarray(ses, dtype=np.float64) ** 2 / s**2)
    kg = k(g, a)
    mean = m + s * (constant + kg @ np.linalg.solve(K, z - constant))
    var = s**2 * (outputscale - np.einsum("ij,ji->i", kg, np.linalg.solve(K, kg.T)))
    return mean, np.sqrt(var)


WORKED = {"alphas": (0.0, 0.3, 0.6, 1.0), "scores": (0.80, 1.25, 1.10, 0.60),
          "ses": (0.05, 0.10, 0.08, 0.20)}


def test_scbo_known_noise_matches_hand_posterior(monkeypatch):
    """Worked example: 4 trials with given standard errors, the GP fitted on them only.

    m = 0.9375, s = 0.292617 (sample std of the scores), so the standardised noise variances are
    se^2 / s^2 = 0.029197, 0.116788, 0.074745, 0.467153. The fit gave (botorch 0.18.1, CPU)
    lengthscale l = 0.212589 and mean constant c = -0.109461 (no output scale: BoTorch's default
    kernel is a bare RBF). With these, the posterior on alpha = 0, 0.1, ..., 1 is

        mean 0.806746 0.931691 1.089854 1.208750 1.241537 1.192184 1.092633 0.971296 0.849031
             0.750843 0.703105
        std  0.049178 0.097480 0.110306 0.092960 0.111959 0.106442 0.076686 0.130844 0.183209
             0.180440 0.164303

    e.g. at alpha = 1 (se 0.2, the noisiest) the mean 0.703 is pulled from the score 0.60 toward
    the prior mean m + s c = 0.905, and its std 0.164 stays below the se 0.2.
    """
    models = _fitted_models(monkeypatch)
    w = WORKED
    res = SCBO(initial_points=w["alphas"], num_evaluations=4, grid_size=11).run(
        _table(w["alphas"], w["scores"], w["ses"])
    )
    post = res.posterior
    assert post["noise"] == "known"
    assert post["noise_std"] == pytest.approx(np.mean(w["ses"]), abs=1e-15)  # mean given SE
    assert [t.se for t in res.trials] == list(w["ses"])
    model = models[-1]
    assert type(model.likelihood).__name__ == "FixedNoiseGaussianLikelihood"
    s = np.std(w["scores"], ddof=1)
    np.testing.assert_allclose(
        model.likelihood.noise.detach().reshape(-1).numpy(), np.square(w["ses"]) / s**2,
        rtol=1e-12,
    )
    covar = model.covar_module
    outputscale = 1.0
    if hasattr(covar, "outputscale"):  # a ScaleKernel around the RBF (older BoTorch defaults)
        outputscale, covar = float(covar.outputscale.detach()), covar.base_kernel
    assert type(covar).__name__ == "RBFKernel"
    lengthscale = float(covar.lengthscale.detach())
    constant = float(model.mean_module.constant.detach())
    grid = np.linspace(0.0, 1.0, 11)
    mean, std = _hand_posterior(w["alphas"], w["scores"], w["ses"], grid, lengthscale, constant,
                                outputscale)
    np.testing.assert_allclose(post["alpha"], grid, atol=1e-12)
    np.testing.assert_allclose(post["mean"], mean, atol=1e-6)
    np.testing.assert_allclose(post["std"], std, atol=1e-6)
    # the figures of the docstring (hyperparameters from this BoTorch's fit)
    assert (lengthscale, constant) == pytest.approx((0.212589, -0.109461), abs=1e-4)
    np.testing.assert_allclose(post["mean"][::5], [0.806746, 1.192184, 0.703105], atol=1e-4)
    np.testing.assert_allclose(post["std"][::5], [0.049178, 0.106442, 0.164303], atol=1e-4)


def test_scbo_known_noise_is_botorchs_fixed_noise_gp(monkeypatch):
    """The same data given to BoTorch's fixed-noise SingleTaskGP directly, with the fitted
    hyperparameters loaded into it, gives SC-BO's posterior."""
    from botorch.models import SingleTaskGP
    from botorch.models.transforms import Normalize, Standardize

    models = _fitted_models(monkeypatch)
    w = WORKED
    res = SCBO(initial_points=w["alphas"], num_evaluations=4, grid_size=11).run(
        _table(w["alphas"], w["scores"], w["ses"])
    )
    X = torch.tensor(w["alphas"], dtype=torch.float64).unsqueeze(-1)
    Y = torch.tensor(w["scores"], dtype=torch.float64).unsqueeze(-1)
    Yvar = torch.tensor(w["ses"], dtype=torch.float64).square().unsqueeze(-1)
    bounds = torch.tensor([[0.0], [1.0]], dtype=torch.float64)
    gp = SingleTaskGP(X, Y, train_Yvar=Yvar, input_transform=Normalize(d=1, bounds=bounds),
                      outcome_transform=Standardize(m=1))
    gp.load_state_dict(models[-1].state_dict())
    gp.eval()
    with torch.no_grad():
        p = gp.posterior(torch.linspace(0, 1, 11, dtype=torch.float64).unsqueeze(-1))
    np.testing.assert_allclose(res.posterior["mean"], p.mean.reshape(-1).numpy(), atol=1e-12)
    np.testing.assert_allclose(res.posterior["std"], p.variance.sqrt().reshape(-1).numpy(),
                               atol=1e-12)


def test_scbo_known_noise_deterministic():
    f, _ = objective(3)
    r = np.random.default_rng(5)
    ses = {}

    def evaluate(alpha):  # se drawn once per alpha, the score noise at that se
        se = ses.setdefault(alpha, float(r.uniform(0.02, 0.1)))
        return EvalResult(score=f(alpha) + se * float(r.standard_normal()), epochs=1, frames=1,
                          se=se)

    torch.manual_seed(123)
    rng_before = torch.get_rng_state()
    a = SCBO(seed=7, **SMALL).run(evaluate)
    assert torch.equal(torch.get_rng_state(), rng_before)
    r, ses = np.random.default_rng(5), {}
    b = SCBO(seed=7, **SMALL).run(evaluate)
    assert a.posterior["noise"] == "known"
    assert all(math.isfinite(t.se) for t in a.trials)
    assert [t.kind for t in a.trials].count("initial") == 3 and len(a.trials) == 6
    assert a.trials == b.trials and a.posterior == b.posterior
    assert (a.best_alpha, a.best_score) == (b.best_alpha, b.best_score)


def test_scbo_large_se_is_not_interpolated():
    """A spike (3.0 among scores ~1) with se 10 barely moves the posterior; with se 0.01 the
    posterior passes through it. Measured posterior mean at alpha = 0.5: 1.111 (se 10), 2.9998
    (se 0.01), 1.055 for the GP without that trial; std 0.043 and 0.010."""
    alphas, scores = (0.0, 0.25, 0.5, 0.75, 1.0), (1.0, 1.1, 3.0, 1.1, 1.0)

    def mid(se_mid):
        res = SCBO(initial_points=alphas, num_evaluations=5, grid_size=5).run(
            _table(alphas, scores, (0.05, 0.05, se_mid, 0.05, 0.05))
        )
        return res.posterior["mean"][2], res.posterior["std"][2]

    loose, sure = mid(10.0), mid(0.01)
    without = SCBO(initial_points=(0.0, 0.25, 0.75, 1.0), num_evaluations=4, grid_size=5).run(
        _table((0.0, 0.25, 0.75, 1.0), (1.0, 1.1, 1.1, 1.0), (0.05,) * 4)
    ).posterior["mean"][2]
    assert abs(sure[0] - 3.0) < 0.01 and sure[1] < 0.02
    assert abs(loose[0] - 3.0) > 1.5  # not through the point...
    assert abs(loose[0] - without) < 0.1  # ...but where the other trials put it
    assert loose[1] > 2 * sure[1]


def test_scbo_unknown_se_keeps_inferred_noise():
    """One finite score without an se: the GP infers the noise, and the trials and posterior are
    exactly those of a search without any se."""
    f, _ = objective(3)

    def with_se(evaluate, unknown_at):
        def wrapped(alpha):
            res = evaluate(alpha)
            res.se = math.nan if alpha == unknown_at else 0.05
            return res

        return wrapped

    plain = SCBO(seed=7, **SMALL).run(noisy(f, 0.05, seed=1))
    mixed = SCBO(seed=7, **SMALL).run(with_se(noisy(f, 0.05, seed=1), unknown_at=0.5))
    assert mixed.posterior == plain.posterior and plain.posterior["noise"] == "inferred"
    assert [(t.alpha, t.score, t.acq_value) for t in mixed.trials] == [
        (t.alpha, t.score, t.acq_value) for t in plain.trials
    ]
    assert math.isnan(mixed.trials[1].se) and mixed.trials[0].se == 0.05
    assert all(math.isnan(t.se) for t in plain.trials)


def test_train_data_known_noise_penalty_and_floor():
    trials = [
        Trial(0.0, 1.0, 1, 1, se=0.1),
        Trial(0.5, math.nan, 1, 1, se=math.nan),  # diverged: its se is not looked at
        Trial(0.7, 2.0, 1, 1, se=0.0),  # exact: floored
        Trial(1.0, -math.inf, 1, 1, se=0.001),
        Trial(0.9, 1.5, 1, 1, se=0.3),
    ]
    X, Y, Yvar = SCBO._train_data(trials)
    assert X.reshape(-1).tolist() == [0.0, 0.5, 0.7, 1.0, 0.9]
    assert Y.reshape(-1).tolist() == [1.0, 1.0, 2.0, 1.0, 1.5]  # penalty: lowest finite score
    assert Yvar is not None
    np.testing.assert_allclose(Yvar.reshape(-1).numpy(),
                               [0.01, 0.09, MIN_NOISE_VARIANCE, 0.09, 0.09], rtol=1e-12)
    assert SCBO._train_data([*trials[:4], Trial(0.9, 1.5, 1, 1)])[2] is None
    # a search with an exact score: no warning, a finite posterior, the known noise reported
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = SCBO(initial_points=(0.0, 0.5, 1.0), num_evaluations=4, grid_size=11).run(
            lambda a: EvalResult(score=0.0, epochs=1, frames=1, se=0.0)
        )
    assert res.posterior["noise"] == "known" and res.posterior["noise_std"] == 0.0
    assert np.isfinite(res.posterior["mean"]).all() and np.isfinite(res.posterior["std"]).all()


@pytest.mark.parametrize("se, match", [(-0.1, "se=-0.1"), (math.inf, "se=inf"), ("x", "se='x'"),
                                       (True, "se=True")])
def test_bad_se(se, match):
    with pytest.raises(SearchError, match=match):
        FixedAlpha(0.5).run(lambda a: EvalResult(score=1.0, epochs=1, frames=1, se=se))


def test_se_none_is_unknown():
    res = FixedAlpha(0.5).run(lambda a: EvalResult(score=1.0, epochs=1, frames=1, se=None))
    assert math.isnan(res.trials[0].se)


def test_trial_record_se_json():
    old = {"alpha": 0.5, "score": 1.0, "epochs": 2, "frames": 3, "index": 1, "kind": "grid",
           "acq_value": -2.0}  # written before the se field
    t = TrialRecord.from_json(old)
    assert math.isnan(t.se) and (t.alpha, t.kind, t.acq_value) == (0.5, "grid", -2.0)
    assert json.loads(json.dumps(t.to_json(), allow_nan=False))["se"] is None
    given = TrialRecord(0.25, 1.5, 4, 5, 2, "acquisition", -1.0, se=0.125)
    data = json.loads(json.dumps(given.to_json(), allow_nan=False))
    assert data["se"] == 0.125 and TrialRecord.from_json(data) == given
    res = SearchResult(0.25, 1.5, None, [given, t])
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert [x["se"] for x in d["trials"]] == [0.125, None]
