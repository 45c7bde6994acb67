"""Reference solutions of the classroom exercises, one function per exercise, chapter by chapter.

Each function is what a student is asked to write, in plain numpy, as a teacher would write it on
the board: no validation, no vectorisation beyond what the exercise asks. The tests hold each one
equal to the package's own implementation on the checks' hidden cases, and
``hri-workbench exercises solutions OUT_DIR`` copies their source into the exercise notebooks
(:mod:`.notebooks`), so the solutions handed to teachers never drift from the checks.

A function's name is the name of the stub in the notebook (``log_gaussian`` is no exercise: notebook
04 hands it to the students); a solution uses only ``np``, ``math``
and ``NormalDist``, which each exercise notebook imports in its first cell.
"""

from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np

__all__ = [
    "dqn_targets",
    "epsilon",
    "equal_speed_action",
    "f_distance",
    "gaze_reward",
    "gllim_e_step",
    "gllim_forward",
    "gllim_predict",
    "gum_e_step",
    "gum_gamma",
    "holm",
    "log_gaussian",
    "median_ci",
    "per_class_accuracy",
    "significance_marks",
    "tukey_biweight",
    "two_person_geometry",
]

# ---------------------------------------------------------------------------------------------
# chapter 2: group activity recognition


def two_person_geometry(P_i, P_j, heading_i, heading_j):
    """Distance d_ij and angles θ_i, θ_j of the interaction descriptor (§2.4, Fig. 2.2).

    θ_i is measured from the direction P_j − P_i to person i's heading, θ_j from P_i − P_j to
    person j's heading, counter-clockwise, wrapped to (−π, π].
    """
    delta = np.asarray(P_j, dtype=float) - np.asarray(P_i, dtype=float)
    d = math.hypot(delta[0], delta[1])
    line = math.atan2(delta[1], delta[0])

    def wrap(angle):
        return math.pi - (math.pi - angle) % (2 * math.pi)

    return d, wrap(heading_i - line), wrap(heading_j - (line + math.pi))


def f_distance(p, q, lambda1=0.33, lambda2=0.25):
    """Eq. 2.5–2.6: the distance between descriptors p = (d, θ_i, θ_j, a_i, a_j) and q."""
    d1, ti, tj, ai, aj = p
    d2, tk, tl, ak, al = q

    def mu(a, b):  # eq. 2.6: the difference of two angles, invariant to 2π shifts
        return min(abs(a - (b + 2 * k * math.pi)) for k in (1, 0, -1))

    same = 2 - (int(ai == ak) + int(aj == al)) + lambda1 * (mu(ti, tk) + mu(tj, tl))
    swap = 2 - (int(ai == al) + int(aj == ak)) + lambda1 * (mu(ti, tl) + mu(tj, tk))
    return min(same, swap) + lambda2 * abs(d1 - d2)


def per_class_accuracy(truth, predicted):
    """The average per-class accuracy of §2.7.2, in %: each true activity's recall, averaged."""
    truth, predicted = np.asarray(truth), np.asarray(predicted)
    recalls = [np.mean(predicted[truth == c] == c) for c in np.unique(truth)]
    return 100 * float(np.mean(recalls))


# ---------------------------------------------------------------------------------------------
# chapter 3: gaze control


def gaze_reward(faces, speaker_in_view, alpha):
    """Eq. 3.1: R_t = F_{t+1} + α Σ_{t+1}, for arrays over environments."""
    return np.asarray(faces, dtype=float) + alpha * np.asarray(speaker_in_view, dtype=float)


def epsilon(step, total_steps, eps_start=0.9, eps_end=0.1, fraction=0.8):
    """§3.6.3: ε linear from 0.9 to 0.1 over the first 80 % of the steps, then constant."""
    progress = min(step / (fraction * total_steps), 1.0)
    return eps_start + progress * (eps_end - eps_start)


def equal_speed_action(theta, target, step):
    """Table 3.5's *equal speed*: the one unit action of 𝒜 = {∅, ←, ↑, →, ↓} towards ``target``.

    Actions 0 … 4 are stay, left, up, right, down; ``step`` (2,) is one action's displacement.
    Move along the axis with the larger offset in steps (horizontally on a tie); stay when the
    target is within half a step on both axes.
    """
    dx, dy = (np.asarray(target, dtype=float) - np.asarray(theta, dtype=float)) / step
    if max(abs(dx), abs(dy)) <= 0.5:
        return 0
    if abs(dx) >= abs(dy):
        return 3 if dx > 0 else 1
    return 2 if dy > 0 else 4


def dqn_targets(rewards, next_q, gamma, terminated):
    """Eq. 3.5's targets Y = R_t + γ max_a Q(S_{t+1}, a), no bootstrap after a terminal state."""
    rewards, next_q = np.asarray(rewards, dtype=float), np.asarray(next_q, dtype=float)
    keep = 1.0 - np.asarray(terminated, dtype=float)
    return rewards + gamma * keep * next_q.max(axis=1)


# ---------------------------------------------------------------------------------------------
# chapter 4: inverse regression (GLLiM)


def gllim_forward(A, b, sigma, c, Gamma):
    """The forward parameters of one component from its inverse ones (after eq. 4.3).

    ``A`` (D, L), ``b`` (D,), ``sigma`` the diagonal of Σ_k (D,), ``c`` (L,), ``Gamma`` (L, L).
    Returns c*_k, Γ*_k, A*_k, b*_k, Σ*_k.
    """
    sigma_inv = np.diag(1.0 / sigma)
    gamma_inv = np.linalg.inv(Gamma)
    c_star = A @ c + b
    Gamma_star = np.diag(sigma) + A @ Gamma @ A.T
    Sigma_star = np.linalg.inv(gamma_inv + A.T @ sigma_inv @ A)
    A_star = Sigma_star @ A.T @ sigma_inv
    b_star = Sigma_star @ (gamma_inv @ c - A.T @ sigma_inv @ b)
    return c_star, Gamma_star, A_star, b_star, Sigma_star


def log_gaussian(x, mean, cov):
    """Log-densities log N(x_n; mean, cov) of the rows of x (N, d)."""
    diff = x - mean
    _, logdet = np.linalg.slogdet(cov)
    maha = np.einsum("nd,nd->n", diff @ np.linalg.inv(cov), diff)
    return -0.5 * (x.shape[1] * math.log(2 * math.pi) + logdet + maha)


def gllim_e_step(X, Y, weights, means, covariances, A, b, sigma):
    """Eq. 4.5–4.6: the posteriors μ_nk ∝ π_k N(y_n; c_k, Γ_k) N(x_n; A_k y_n + b_k, Σ_k).

    ``sigma`` (K, D) holds the diagonals of the Σ_k. Returns (N, K), each row summing to 1,
    computed in log space (with log-sum-exp) so that distant samples do not underflow.
    """
    K = len(weights)
    log_joint = np.empty((len(X), K))
    for k in range(K):
        log_joint[:, k] = (
            math.log(weights[k])
            + log_gaussian(Y, means[k], covariances[k])
            + log_gaussian(X - Y @ A[k].T, b[k], np.diag(sigma[k]))
        )
    log_joint -= log_joint.max(axis=1, keepdims=True)
    post = np.exp(log_joint)
    return post / post.sum(axis=1, keepdims=True)


def gllim_predict(X, pi, c_star, Gamma_star, A_star, b_star):
    """Eq. 4.4: ŷ = Σ_k ν*_k(x) (A*_k x + b*_k), ν*_k ∝ π_k N(x; c*_k, Γ*_k) (eq. 4.3)."""
    K = len(pi)
    log_gate = np.stack(
        [math.log(pi[k]) + log_gaussian(X, c_star[k], Gamma_star[k]) for k in range(K)], axis=1
    )
    log_gate -= log_gate.max(axis=1, keepdims=True)
    gate = np.exp(log_gate)
    gate /= gate.sum(axis=1, keepdims=True)
    means = np.stack([X @ A_star[k].T + b_star[k] for k in range(K)], axis=1)  # (N, K, L)
    return np.einsum("nk,nkl->nl", gate, means)


# ---------------------------------------------------------------------------------------------
# chapter 5: robust regression (DeepGUM)


def gum_e_step(residuals, pi, covariance, gamma):
    """Eq. 5.2: r_n = π N(δ_n; 0, Σ) / (π N(δ_n; 0, Σ) + (1 − π) γ), one r per row.

    ``covariance`` is the diagonal of Σ (D,). In log space, so that a huge residual gives
    r_n = 0 rather than 0/0.
    """
    residuals = np.asarray(residuals, dtype=float)
    covariance = np.asarray(covariance, dtype=float)
    log_gauss = -0.5 * (
        np.sum(np.log(2 * math.pi * covariance)) + np.sum(residuals**2 / covariance, axis=1)
    )
    with np.errstate(divide="ignore"):
        log_in = np.log(pi) + log_gauss
        log_out = np.full_like(log_in, np.log(1 - pi) + np.log(gamma))
    return np.exp(log_in - np.logaddexp(log_in, log_out))


def gum_gamma(residuals, responsibilities):
    """Eq. 5.4–5.6: 1/γ = Π_d 2 √(3 (C_d2 − C_d1²)), moments weighted by 1 − r_n."""
    residuals = np.asarray(residuals, dtype=float)
    w = 1.0 - np.asarray(responsibilities, dtype=float)
    w = w / w.sum()  # (1 − r_n) / (N − N_r), eq. 5.5–5.6
    c1 = w @ residuals
    c2 = w @ residuals**2
    return 1.0 / np.prod(2.0 * np.sqrt(3.0 * (c2 - c1**2)))


def tukey_biweight(u, c=4.685):
    """Tukey's biweight ρ_c(u) and its weight w(u) = ρ'(u)/u, the Biweight baseline of §5.4.

    ρ_c(u) = c²/6 (1 − (1 − (u/c)²)³) and w(u) = (1 − (u/c)²)² for |u| ≤ c; c²/6 and 0 beyond.
    """
    u = np.asarray(u, dtype=float)
    inside = np.clip(1.0 - (u / c) ** 2, 0.0, None)
    return c**2 / 6.0 * (1.0 - inside**3), inside**2


# ---------------------------------------------------------------------------------------------
# chapter 6: the statistics of §6.4


def median_ci(x, level=0.95):
    """§6.4.2: the j-th and k-th order statistics, j, k = ⌈nq ∓ z √(nq(1 − q))⌉, 1-based.

    z = 1.96 at 95 %; clipped to [1, n] for small samples.
    """
    xs = np.sort(np.asarray(x, dtype=float))
    n, q = len(xs), 0.5
    z = 1.96 if level == 0.95 else NormalDist().inv_cdf((1 + level) / 2)
    sd = math.sqrt(n * q * (1 - q))
    j = min(max(math.ceil(n * q - z * sd), 1), n)
    k = min(max(math.ceil(n * q + z * sd), 1), n)
    return xs[j - 1], xs[k - 1]


def holm(pvalues):
    """Holm's step-down adjusted p-values (§6.4, ref. [72]), in the order given.

    Sorted p_(1) ≤ … ≤ p_(m): adjusted p_(i) = max_{l ≤ i} min(1, (m − l + 1) p_(l)).
    """
    p = np.asarray(pvalues, dtype=float)
    m = len(p)
    order = np.argsort(p, kind="stable")
    stepped = np.minimum(1.0, (m - np.arange(m)) * p[order])
    adjusted = np.empty(m)
    adjusted[order] = np.maximum.accumulate(stepped)
    return adjusted


def significance_marks(p, symbol="*"):
    """§6.4.1: the symbol once for p < 0.05, twice for p < 0.01, three times for p < 0.001."""
    if p < 0.001:
        return symbol * 3
    if p < 0.01:
        return symbol * 2
    if p < 0.05:
        return symbol
    return ""
