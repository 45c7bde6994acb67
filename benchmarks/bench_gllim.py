"""Peer comparison of our GLLiM (thesis §4.3–4.4) on one data set, in one run.

    .venv/bin/python benchmarks/bench_gllim.py [--iters M] [--n N] [--profile]

Data: N = 10 000 samples (8 000 train, 2 000 test) drawn from a random GLLiM with K = 10,
D = 512, L = 3, full Γ_k and isotropic Σ_k (``sample_gllim`` below). Three methods, each run
for a fixed number M of EM iterations (default 10, no early stop; the whole run takes about
2.5 minutes on 2 busy cores, 20 iterations about 4.5) so that the time per iteration compares
like with like:

1. ours: ``GLLiM(n_components=10, covariance_type="iso", max_iter=M, tol=0)``. Its
   initialisation (K-means then a GMM on y, ``initial_responsibilities``) is timed apart and
   passed in as ``init``, so the fit time is EM alone (plus the forward parameters).
2. scikit-learn's ``GaussianMixture(10, covariance_type="full")`` on the joint (x, y) space
   (D + L = 515 dimensions), predicting by Gaussian mixture regression: E[y | x] =
   Σ_k ν_k(x) (μ_y,k + Σ_yx,k Σ_xx,k⁻¹ (x − μ_x,k)), ν_k(x) ∝ π_k N(x; μ_x,k, Σ_xx,k) in log
   space. Its K-means initialisation is timed apart (``_initialize_parameters``).
3. ``xllim`` 2.0.11 (PyPI; C++/Armadillo with pybind11 bindings), GLLiM(K, D, L, "full",
   "iso"), run in a subprocess with its *own* virtual environment (the data go through a
   temporary .npz file) so that the project venv stays clean. Create that venv once with::

       python3.11 -m venv /tmp/xllim-venv
       /tmp/xllim-venv/bin/pip install xllim==2.0.11 numpy

   (or point ``XLLIM_PYTHON`` at another interpreter that has ``xllim``). When it is missing,
   xllim is skipped with a message. Its Python API (pybind11, positional arguments only; found
   with ``help()``; note xllim's X is the *low*-dimensional variable, arrays are (dim, N))::

       g = xllim.GLLiM(K, D, L, gamma_type, sigma_type)          # D = dim of the features
       g.initialize(T, Y, gllim_em_iteration, gllim_em_floor, gmm_kmeans_iteration,
                    gmm_em_iteration, gmm_floor, nb_experiences, seed, verbose)
       g.train(T, Y, max_iteration, ratio_ll, floor, verbose)    # ratio_ll=-inf: no early stop
       g.inverseDensities(Y_test, K_merged=0, merging_threshold=1e-10, verbose=0).fullGMM.mean
       g.getParams()  -> .Pi (1, K), .A (K, D, L), .B (K, D), .C (K, L), .Gamma (K, L, L),
                         .Sigma (K, 1) for "iso"
       g.getInsights().log_likelihood  -> (max_iteration + 1, 1), -inf where not run

   with T the (L, N) targets and Y the (D, N) features.

Timings are wall-clock on whatever BLAS threads each library uses by default; on a shared
machine they move with the load (the script prints the load average). ``--profile`` runs our
fit under cProfile and prints the hottest functions. This is not part of the test suite.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

# Only numpy at the top: this file also runs as the xllim worker (``--xllim-worker``) in xllim's
# own venv, which has numpy and xllim only; the project's packages are imported where used.

K, D, L = 10, 512, 3
XLLIM_PYTHON = os.environ.get("XLLIM_PYTHON", "/tmp/xllim-venv/bin/python")
XLLIM_PREDICT_POINTS = 5  # xllim's inverseDensities is timed (and checked) on this many points
XLLIM_VENV_HELP = (
    "python3.11 -m venv /tmp/xllim-venv && /tmp/xllim-venv/bin/pip install xllim==2.0.11 numpy"
)


# --------------------------------------------------------------------------------- data


def sample_gllim(rng, n, *, K=K, D=D, L=L, sep=2.0, noise=(0.1, 0.5)):
    """(X (n, D), y (n, L)) from a random GLLiM: full Γ_k, isotropic Σ_k = σ_k² I."""
    pi = rng.dirichlet(np.full(K, 5.0))
    c = rng.normal(0.0, sep, (K, L))
    gamma = np.empty((K, L, L))
    for k in range(K):
        M = rng.normal(size=(L, L))
        gamma[k] = 0.3 * (M @ M.T / L + 0.5 * np.eye(L))
    A = rng.normal(size=(K, D, L))
    b = rng.normal(0.0, 2.0, (K, D))
    sd = rng.uniform(*noise, K)
    z = rng.choice(K, n, p=pi)
    y = np.empty((n, L))
    for k in range(K):
        idx = z == k
        y[idx] = rng.multivariate_normal(c[k], gamma[k], idx.sum())
    X = np.empty((n, D))
    for k in range(K):
        idx = z == k
        X[idx] = y[idx] @ A[k].T + b[k] + sd[k] * rng.normal(size=(idx.sum(), D))
    return X, y


def errors(y_hat, y):
    err = y_hat - y
    return float(np.mean(np.abs(err))), float(np.sqrt(np.mean(err**2)))


# --------------------------------------------------------------------------------- methods


def run_ours(X, y, X_test, iters, seed):
    from hri_workbench.regression.gllim import GLLiM  # not in the xllim venv (top of file)

    params = dict(n_components=K, covariance_type="iso", max_iter=iters, tol=0.0)
    t0 = time.perf_counter()
    resp = GLLiM(random_state=seed, **params).initial_responsibilities(y)
    t_init = time.perf_counter() - t0
    t0 = time.perf_counter()
    model = GLLiM(init=resp, **params).fit(X, y)
    t_fit = time.perf_counter() - t0
    return dict(
        init=t_init,
        fit=t_fit,
        n_iter=model.n_iter_,
        pred=model.predict(X_test),
        loglik=model.log_likelihood_[-1],
    )


def gmr_predict(gmm, X_test, d):
    """E[y | x] of a joint full-covariance GMM on (x, y), x the first d coordinates."""
    from scipy import linalg  # not in the xllim venv (top of file)
    from scipy.special import logsumexp

    n, n_comp = len(X_test), len(gmm.weights_)
    log_w = np.empty((n, n_comp))
    cond = np.empty((n_comp, n, gmm.means_.shape[1] - d))
    for k in range(n_comp):
        mu, S = gmm.means_[k], gmm.covariances_[k]
        chol = linalg.cholesky(S[:d, :d], lower=True)
        Z = linalg.solve_triangular(chol, (X_test - mu[:d]).T, lower=True)  # (d, n)
        W = linalg.solve_triangular(chol, S[:d, d:], lower=True)  # Σ_xx^{-1/2} Σ_xy, (d, L)
        logdet = 2.0 * np.sum(np.log(np.diag(chol)))
        maha = np.einsum("ij,ij->j", Z, Z)
        log_w[:, k] = np.log(gmm.weights_[k]) - 0.5 * (d * np.log(2 * np.pi) + logdet + maha)
        cond[k] = mu[d:] + Z.T @ W  # μ_y + Σ_yx Σ_xx⁻¹ (x − μ_x)
    nu = np.exp(log_w - logsumexp(log_w, axis=1, keepdims=True))
    return np.einsum("nk,knl->nl", nu, cond)


def run_sklearn_gmm(X, y, X_test, iters, seed):
    from sklearn.exceptions import ConvergenceWarning  # not in the xllim venv (top of file)
    from sklearn.mixture import GaussianMixture

    gmm = GaussianMixture(
        n_components=K, covariance_type="full", max_iter=iters, tol=0.0, random_state=seed
    )
    timed = {}
    original = gmm._initialize_parameters

    def timed_init(*args, **kwargs):  # time the K-means initialisation inside fit
        t0 = time.perf_counter()
        original(*args, **kwargs)
        timed["init"] = time.perf_counter() - t0

    gmm._initialize_parameters = timed_init
    Z = np.hstack([X, y])
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        gmm.fit(Z)
    t_total = time.perf_counter() - t0
    del gmm._initialize_parameters
    return dict(
        init=timed["init"],
        fit=t_total - timed["init"],
        n_iter=gmm.n_iter_,
        pred=gmr_predict(gmm, X_test, X.shape[1]),
        loglik=float(gmm.score(Z)),
    )


def run_xllim(X, y, X_test, iters, seed):
    """Run xllim in its own venv (a subprocess running this file with --xllim-worker)."""
    if not Path(XLLIM_PYTHON).exists():
        print(
            f"[skip] xllim: no interpreter at {XLLIM_PYTHON}; create it with\n  {XLLIM_VENV_HELP}"
        )
        return None
    check = subprocess.run(
        [XLLIM_PYTHON, "-c", "import xllim; print(xllim.__version__)"],
        capture_output=True,
        text=True,
    )
    if check.returncode != 0:
        print(
            f"[skip] xllim: not importable by {XLLIM_PYTHON}; install it with\n  {XLLIM_VENV_HELP}"
        )
        return None
    with tempfile.TemporaryDirectory() as tmp:
        src, dst = Path(tmp) / "data.npz", Path(tmp) / "result.npz"
        np.savez(src, X=X, y=y, X_test=X_test, iters=iters, seed=seed)
        proc = subprocess.run(
            [XLLIM_PYTHON, __file__, "--xllim-worker", str(src), str(dst)],
            capture_output=True,
            text=True,
        )
        if proc.returncode != 0:
            print(f"[skip] xllim failed:\n{proc.stderr[-3000:]}")
            return None
        res = dict(np.load(dst))
    res["version"] = check.stdout.strip()
    for key in ("init", "fit", "loglik", "reported_loglik", "predict_s_per_point", "predict_gap"):
        res[key] = float(res[key])
    res["n_iter"] = int(res["n_iter"])
    return res


def xllim_worker(src: str, dst: str) -> None:
    """Fit xllim on the data of ``src``, write its results to ``dst`` (in the xllim venv)."""
    import xllim  # only in the xllim venv

    data = np.load(src)
    X, y, X_test = data["X"], data["y"], data["X_test"]
    iters, seed = int(data["iters"]), int(data["seed"])
    T, Y = np.asfortranarray(y.T), np.asfortranarray(X.T)  # xllim: (L, N) targets, (D, N)
    g = xllim.GLLiM(K, X.shape[1], y.shape[1], "full", "iso")
    floor = 1e-8
    t0 = time.perf_counter()
    # gllim_em_iteration=1 (0 crashes), floor, gmm_kmeans_iteration, gmm_em_iteration, floor,
    # nb_experiences=1, seed, verbose
    g.initialize(T, Y, 1, floor, 10, 10, floor, 1, seed, 0)
    t_init = time.perf_counter() - t0
    t0 = time.perf_counter()
    g.train(T, Y, iters, -np.inf, floor, 0)  # ratio_ll = -inf: run all iterations
    t_fit = time.perf_counter() - t0
    ll = np.asarray(g.getInsights().log_likelihood).ravel()
    p = g.getParams()
    pi, A, B, C = np.ravel(p.Pi), np.asarray(p.A), np.asarray(p.B), np.asarray(p.C)
    G, S = np.asarray(p.Gamma), np.ravel(p.Sigma)
    # xllim's own prediction costs seconds per test point at D=512 (inverseDensities), so the
    # test error uses E[y | x] from its trained parameters by the closed-form forward model;
    # inverseDensities runs on a few points to time it and to check that both agree
    pred = forward_mean(X_test, pi, A, B, C, G, S)
    n_check = min(XLLIM_PREDICT_POINTS, len(X_test))
    t0 = time.perf_counter()
    own = g.inverseDensities(np.asfortranarray(X_test[:n_check].T), K_merged=0).fullGMM.mean
    t_pred = (time.perf_counter() - t0) / n_check
    pred_gap = float(np.max(np.abs(np.asarray(own).T - pred[:n_check])))
    # the observed-data log-likelihood of the trained parameters, per sample (as ours)
    n, d = X.shape
    lj = np.empty((n, len(pi)))
    for k in range(len(pi)):
        chol = np.linalg.cholesky(G[k])
        z = np.linalg.solve(chol, (y - C[k]).T)
        ly = -0.5 * (y.shape[1] * np.log(2 * np.pi) + 2 * np.log(np.diag(chol)).sum())
        ly = ly - 0.5 * np.einsum("ij,ij->j", z, z)
        R = X - y @ A[k].T - B[k]
        lx = -0.5 * (d * np.log(2 * np.pi * S[k]) + np.einsum("ij,ij->i", R, R) / S[k])
        lj[:, k] = np.log(pi[k]) + ly + lx
    m = lj.max(axis=1, keepdims=True)
    loglik = float(np.mean(m[:, 0] + np.log(np.exp(lj - m).sum(axis=1))))
    np.savez(
        dst,
        init=t_init,
        fit=t_fit,
        n_iter=int(np.isfinite(ll).sum()),
        pred=pred,
        loglik=loglik,
        reported_loglik=ll[np.isfinite(ll)][-1],
        predict_s_per_point=t_pred,
        predict_gap=pred_gap,
    )


def forward_mean(X, pi, A, B, C, G, S):
    """E[y | x] (eq. 4.4) of a GLLiM with isotropic Σ_k = S_k I, via Woodbury (numpy only)."""
    n, d = X.shape
    n_comp, L = C.shape
    log_w = np.empty((n, n_comp))
    cond = np.empty((n_comp, n, L))
    for k in range(n_comp):
        G_inv = np.linalg.inv(G[k])
        P = G_inv + A[k].T @ A[k] / S[k]  # Σ*_k⁻¹
        Sig = np.linalg.inv(P)
        cond[k] = (X @ A[k] / S[k] + G_inv @ C[k] - A[k].T @ B[k] / S[k]) @ Sig  # A*x + b*
        R = X - (A[k] @ C[k] + B[k])  # x − c*_k
        u = R @ A[k] / S[k]
        maha = np.einsum("ij,ij->i", R, R) / S[k] - np.einsum("ij,jk,ik->i", u, Sig, u)
        logdet = d * np.log(S[k]) + np.linalg.slogdet(G[k])[1] + np.linalg.slogdet(P)[1]
        log_w[:, k] = np.log(pi[k]) - 0.5 * (d * np.log(2 * np.pi) + logdet + maha)
    m = log_w.max(axis=1, keepdims=True)
    nu = np.exp(log_w - m)
    nu /= nu.sum(axis=1, keepdims=True)
    return np.einsum("nk,knl->nl", nu, cond)


# --------------------------------------------------------------------------------- main


def profile_ours(X, y, iters, seed):
    from hri_workbench.regression.gllim import GLLiM  # not in the xllim venv (top of file)

    params = dict(n_components=K, covariance_type="iso", max_iter=iters, tol=0.0)
    resp = GLLiM(random_state=seed, **params).initial_responsibilities(y)
    prof = cProfile.Profile()
    prof.enable()
    GLLiM(init=resp, **params).fit(X, y)
    prof.disable()
    stats = pstats.Stats(prof).strip_dirs()
    print("\ncProfile of our fit (EM only), by total time in each function:")
    stats.sort_stats("tottime").print_stats(15)
    print("by cumulative time:")
    stats.sort_stats("cumulative").print_stats(20)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--iters", type=int, default=10, help="EM iterations per method")
    ap.add_argument("--n", type=int, default=10_000, help="samples (80%% train)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--profile", action="store_true", help="cProfile our fit afterwards")
    ap.add_argument("--skip", nargs="*", default=[], choices=["ours", "sklearn", "xllim"])
    args = ap.parse_args(argv)

    rng = np.random.default_rng(args.seed)
    X_all, y_all = sample_gllim(rng, args.n)
    n_train = int(0.8 * args.n)
    X, y, X_test, y_test = X_all[:n_train], y_all[:n_train], X_all[n_train:], y_all[n_train:]
    print(
        f"data: N={args.n} ({n_train} train), D={D}, L={L}, K={K}; {args.iters} EM iterations "
        f"each; {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}"
    )

    runners = {
        "ours GLLiM (iso Σ)": ("ours", run_ours),
        "sklearn GMM joint + GMR": ("sklearn", run_sklearn_gmm),
        "xllim GLLiM (full Γ, iso Σ)": ("xllim", run_xllim),
    }
    results = {}
    for name, (key, fn) in runners.items():
        if key in args.skip:
            continue
        t0 = time.perf_counter()
        res = fn(X, y, X_test, args.iters, args.seed)
        if res is None:
            continue
        res["mae"], res["rmse"] = errors(res["pred"], y_test)
        results[name] = res
        print(f"  {name}: done in {time.perf_counter() - t0:.1f} s")
    if "xllim GLLiM (full Γ, iso Σ)" in results:
        r = results["xllim GLLiM (full Γ, iso Σ)"]
        print(
            f"  xllim {r['version']}: its own last reported log-likelihood "
            f"{r['reported_loglik']:.4f}; inverseDensities {r['predict_s_per_point']:.2f} s "
            f"per test point (on {XLLIM_PREDICT_POINTS}), max |its E[y|x] − closed form| = "
            f"{r['predict_gap']:.2e} (the table's test error uses the closed form on its "
            "trained parameters)"
        )

    ref = results.get("ours GLLiM (iso Σ)")
    head = (
        f"{'method':<28} {'init s':>7} {'iters':>5} {'s/iter':>7} {'×ours':>6} "
        f"{'MAE':>8} {'×ours':>6} {'RMSE':>8} {'train loglik/n':>14}"
    )
    print("\n" + head + "\n" + "-" * len(head))
    for name, r in results.items():
        per_iter = r["fit"] / max(r["n_iter"], 1)
        t_ratio = per_iter / (ref["fit"] / ref["n_iter"]) if ref else float("nan")
        e_ratio = r["mae"] / ref["mae"] if ref else float("nan")
        print(
            f"{name:<28} {r['init']:>7.2f} {r['n_iter']:>5d} {per_iter:>7.3f} {t_ratio:>6.2f} "
            f"{r['mae']:>8.4f} {e_ratio:>6.2f} {r['rmse']:>8.4f} {r['loglik']:>14.3f}"
        )
    print(
        "s/iter: fit time without the initialisation / iterations (ours: includes the forward "
        "parameters; GMM: the log-likelihood of each iteration). train loglik/n: observed-data "
        "log-likelihood per training sample of the fitted density of (x, y)."
    )
    if args.profile:
        profile_ours(X, y, args.iters, args.seed)


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--xllim-worker":
        xllim_worker(sys.argv[2], sys.argv[3])
    else:
        main()
