"""The outage probability of MRC under Rician fading, (O4)-(O8) of docs/model.md, computed with
the Python standard library alone, by a method Umbra does not use.

F = sum_i w_i y'_i, with w_i a link's mean SNR (a term of (3)) and y'_i independent Rician power
gains of factor K and unit mean. Each y' is a Poisson mixture of gammas: given J ~ Poisson(K),
y' ~ Gamma(1 + J, scale 1/(K+1)); so w_i y'_i | J_i ~ Gamma(1 + J_i, theta_i), theta_i = w_i/(K+1).
With beta = min_i theta_i, a Gamma(s, theta) is a negative-binomial mixture of Gamma(s + m, beta)
(m ~ NB(s, p), p = beta/theta), so F is a mixture of Gamma(N + k, beta) over k = 0, 1, ...:

    P(F < C) = sum_k a_k * P(Gamma(N + k, 1) < C/beta)

whose weights a_k are the coefficients of G(z) = prod_i p_i/(1 - q_i z) * exp(K(p_i z/(1 - q_i z) - 1))
(q_i = 1 - p_i), given by G' = G * B: (n + 1) a_{n+1} = sum_{k<=n} b_k a_{n-k},
b_k = sum_i q_i^(k+1) + K p_i (k+1) q_i^k. Every term is positive, so the sum keeps its relative
precision in the lower tail; it stops when the rest is provably below 1e-16 of the sum (Ruben's
series, in the form of a gamma mixture). The Chernoff bound (O6) and the single-link factor of
(O7) are here too, as the between-slot check needs them.
"""

import math
from operator import mul

REL_TOL = 1e-16
RESCALE = 1e250
LOG_RESCALE = math.log(RESCALE)


def _gamma_lower_table(y, m_lo, m_hi):
    """P(Gamma(m, 1) < y) for integer m in m_lo..m_hi, as a list: the Poisson(y) upper tail
    sum_{r >= m} e^-y y^r / r!, summed from far above m_hi downwards (positive terms only, the
    ratio t_{r-1} = t_r r / y on a rescaled copy)."""
    if y <= 0.0:
        return [0.0] * (m_hi - m_lo + 1)
    top = int(max(m_hi, y) + 40.0 + 12.0 * math.sqrt(y)) + 1
    log_scale = -y + top * math.log(y) - math.lgamma(top + 1.0)
    term, tail = 1.0, 0.0
    table = [0.0] * (m_hi - m_lo + 1)
    for r in range(top, m_lo - 1, -1):
        tail += term
        if r <= m_hi:
            table[r - m_lo] = min(math.exp(math.log(tail) + log_scale), 1.0)
        term *= r / y
        if term > RESCALE:
            term /= RESCALE
            tail /= RESCALE
            log_scale += LOG_RESCALE
    return table


def _series(weights, threshold, k_factor, max_terms):
    """Yields (lower, upper) bounds on P(F < threshold) after each term of the series: the
    partial sum (every term is positive) and the partial sum plus a bound on the rest."""
    w = [x for x in weights if x > 0.0]
    if threshold <= 0.0:
        yield 0.0, 0.0
        return
    if not w:
        yield 1.0, 1.0
        return
    n_links = len(w)
    kf = float(k_factor)
    theta = [x / (kf + 1.0) for x in w]
    beta = min(theta)
    p = [beta / t for t in theta]
    q = [1.0 - x for x in p]
    qpow = [1.0] * n_links  # q_i^n
    y = threshold / beta
    # log a_0 = sum log p_i - N K; the recursion runs on a copy scaled so that a_0 = 1.
    log_scale = sum(math.log(x) for x in p) - n_links * kf
    a = [1.0]
    b = []
    table = _gamma_lower_table(y, n_links, n_links + int(y + 10.0 * math.sqrt(y)) + 64)
    total = 0.0  # sum_k a_k P(Gamma(N + k) < y), scaled
    mass = 0.0  # sum_k a_k, scaled; the true sum of all a_k is 1
    unscale = math.exp(log_scale) if log_scale > -700.0 else None
    kp = [kf * x for x in p]
    n = 0
    while True:
        if n + 1 >= len(table):
            table = _gamma_lower_table(y, n_links, n_links + 2 * len(table))
        total += a[n] * table[n]
        mass += a[n]
        # The terms still to come weigh 1 - (mass so far) in all, each times at most
        # P(Gamma(N + n + 1) < y) (P falls as the shape grows).
        if unscale is not None:
            true_total, true_mass = total * unscale, mass * unscale
        else:
            true_total = math.exp(math.log(total) + log_scale) if total > 0.0 else 0.0
            true_mass = math.exp(math.log(mass) + log_scale)
        rest = min(table[n + 1], max(1.0 - true_mass, 0.0))
        yield min(true_total, 1.0), min(true_total + rest, 1.0)
        if rest <= REL_TOL * true_total or rest < 1e-320:
            return
        if n >= max_terms:
            raise ArithmeticError(f"outage series did not converge in {max_terms} terms (weights {weights})")
        n1 = n + 1
        b.append(sum(qp * (x + k * n1) for x, qp, k in zip(q, qpow, kp)))
        qpow = [qp * x for qp, x in zip(qpow, q)]
        nxt = sum(map(mul, b, reversed(a))) / n1
        a.append(nxt)
        if nxt > RESCALE:
            a = [x / RESCALE for x in a]
            total /= RESCALE
            mass /= RESCALE
            log_scale += LOG_RESCALE
            unscale = math.exp(log_scale) if log_scale > -700.0 else None
        n = n1


def outage_probability(weights, threshold, k_factor, max_terms=200000):
    """P(sum_i w_i y'_i < threshold), y'_i independent Rician power gains (factor K, unit mean)."""
    lower = 0.0
    for lower, _ in _series(weights, threshold, k_factor, max_terms):
        pass
    return lower


def outage_exceeds(weights, threshold, k_factor, epsilon, max_terms=200000):
    """Whether P(F < threshold) > epsilon, stopping as soon as the bounds decide it."""
    lower = upper = 0.0
    for lower, upper in _series(weights, threshold, k_factor, max_terms):
        if lower > epsilon:
            return True
        if upper <= epsilon:
            return False
    return lower > epsilon


def log_laplace(weights, s, k_factor):
    """log E[e^(-s F)], (O4)."""
    kf = float(k_factor)
    return sum(math.log((kf + 1.0) / (kf + 1.0 + w * s)) - kf * w * s / (kf + 1.0 + w * s) for w in weights)


def chernoff_bound(weights, threshold, k_factor):
    """min_{s > 0} e^(s C) Lambda(s), (O6), by bisection on the derivative (any s is a bound)."""
    kf = float(k_factor)

    def slope(s):
        # d/ds [s C + log Lambda(s)]
        return threshold - sum(w / (kf + 1.0 + w * s) + kf * w * (kf + 1.0) / (kf + 1.0 + w * s) ** 2 for w in weights)

    if slope(0.0) >= 0.0:
        return 1.0
    lo, hi = 0.0, 1.0
    while slope(hi) < 0.0:
        lo, hi = hi, hi * 2.0
        if hi > 1e300:
            return 0.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if slope(mid) < 0.0:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-15 * hi:
            break
    s = 0.5 * (lo + hi)
    return min(1.0, math.exp(s * threshold + log_laplace(weights, s, k_factor)))


def single_link_factor(k_factor, epsilon):
    """r with chernoff_bound([r], 1, K) = epsilon: sum_i w_i >= r C guarantees (O8) ((O7))."""
    lo, hi = 1.0, 2.0
    while chernoff_bound([hi], 1.0, k_factor) > epsilon:
        lo, hi = hi, hi * 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if chernoff_bound([mid], 1.0, k_factor) > epsilon:
            lo = mid
        else:
            hi = mid
    return hi


class OutageJudge:
    """Decides (O8) at an instant: by the necessary mean condition (O7), the sufficient
    single-link factor (O7), the Chernoff bound (O6), and the exact series otherwise."""

    def __init__(self, k_factor, epsilon):
        self.k = k_factor
        self.eps = epsilon
        self.factor = single_link_factor(k_factor, epsilon)

    def holds(self, weights, threshold):
        mean = sum(weights)
        if mean < (1.0 - self.eps) * threshold:
            return False  # Markov: P(F < C) >= 1 - E F / C > eps
        if mean >= self.factor * threshold * (1.0 + 1e-12):
            return True
        if chernoff_bound(weights, threshold, self.k) <= self.eps:
            return True
        return not outage_exceeds(weights, threshold, self.k, self.eps)
