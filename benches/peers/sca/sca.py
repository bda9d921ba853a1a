"""Successive convex approximation (SCA) of one interval of problem (9)-(13), with CVXPY.

Each iteration linearises the problem at the current iterate (README.md, "Formulation"):
the headings' cosines and sines in (13), (10) from below in the squared distances, (11) and
(12) by the first-order lower bound on a distance, and (9) by fixing the sign of each
delta alpha and delta d and linearising alpha and d. The convex subproblem (a second-order
cone program) is built once per scenario with CVXPY parameters (DPP), so an iteration only
sets parameter values and calls the solver. Constraint violations enter the subproblem as
slacks with an exact penalty; a trust region on headings and altitudes is grown or shrunk by
the ratio of the true to the predicted improvement of the penalised objective.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np

import model as m


@dataclass(frozen=True)
class Options:
    penalty: float = 100.0  # rho: initial weight of the normalised violations in the merit
    penalty_growth: float = 10.0  # rho is multiplied by this when SCA stops short of feasibility
    penalty_max: float = 1e6
    radius_rad: float = 0.5  # initial trust radius on each heading theta_l
    radius_max_rad: float = math.pi
    radius_min_rad: float = 1e-4
    altitude_per_rad_m: float = 50.0  # trust radius on each z_l, per radian of radius
    relative_tolerance: float = 1e-4  # stop when an accepted step changes the merit by less
    max_iterations: int = 100  # subproblems per start, all penalty weights together
    accept_ratio: float = 0.1  # accept a step when true/predicted improvement is at least this
    expand_ratio: float = 0.75  # and double the radius when it is at least this
    snr_margin_db: float = 1e-4  # planned (10) at C + this
    distance_margin_m: float = 1e-3  # planned (11) and (12) this far beyond d_safe and D_i
    solver: str = "CLARABEL"
    length_unit_m: float = 100.0  # the subproblem's positions are in this unit (conditioning)


@dataclass
class Iterate:
    headings: np.ndarray  # (N, L+1): theta_0..theta_L
    altitudes: np.ndarray  # (N, L): z_1..z_L
    positions: np.ndarray  # (N, L, 3): (13) flown exactly with these controls
    objective: float  # (9)
    violation: float  # normalised violations of (10)-(12) with the planning margins
    merit: float  # objective - rho * violation


def with_penalty(it: Iterate, rho: float) -> Iterate:
    return Iterate(
        it.headings, it.altitudes, it.positions, it.objective, it.violation, it.objective - rho * it.violation
    )


@dataclass
class Result:
    best: Iterate
    iterations: int  # subproblems solved
    accepted: int
    converged: bool  # stopped on the relative change (not on the iteration or radius limit)
    penalty: float  # rho at the end
    history: list[float] = field(default_factory=list)  # merit after each accepted step


def violation(s: m.Scenario, positions: np.ndarray, first_step: int, opt: Options) -> float:
    """Sum of normalised shortfalls: (10) max(0, 1 - F/C'), (11) max(0, 1 - delta/d'),
    (12) max(0, 1 - mean d/D'), with C', d', D' the thresholds raised by the margins."""
    f = m.snr_terms(s, positions).sum(axis=0)
    c = np.array([s.threshold_linear(first_step + l) for l in range(positions.shape[1])])
    v = np.maximum(0.0, 1.0 - f / (c * 10.0 ** (opt.snr_margin_db / 10.0))).sum()  # (10)
    d_safe = s.d_safe_m + opt.distance_margin_m
    for i, h in m.pairs_of(len(s.uavs)):
        v += np.maximum(0.0, 1.0 - np.linalg.norm(positions[i] - positions[h], axis=1) / d_safe).sum()  # (11)
    dmin = np.array([u.mean_distance_min_m for u in s.uavs]) + opt.distance_margin_m
    v += np.maximum(0.0, 1.0 - m.distances(s, positions).mean(axis=2) / dmin[:, None]).sum()  # (12)
    return float(v)


def make_iterate(s, start, headings, altitudes, first_step, opt, rho=None) -> Iterate:
    p = m.fly(s, start, headings, altitudes)
    obj = m.objective(s, start, p)
    v = violation(s, p, first_step, opt)
    return Iterate(headings, altitudes, p, obj, v, obj - (opt.penalty if rho is None else rho) * v)


def project(s: m.Scenario, start: m.State, headings: np.ndarray, altitudes: np.ndarray):
    """Clip a solver's controls onto |u| <= U, |w| <= W and the band (solver tolerances)."""
    h = headings.copy()
    z = altitudes.copy()
    for i, u in enumerate(s.uavs):
        turn, climb = u.turn_rate_rps * s.slot_s, u.climb_rate_mps * s.slot_s
        h[i, 0] = start.heading_rad[i]
        zp = start.position_m[i, 2]
        for l in range(z.shape[1]):
            if l + 1 < h.shape[1] - 1:
                h[i, l + 1] = h[i, l] + np.clip(headings[i, l + 1] - h[i, l], -turn, turn)
            zp = float(np.clip(np.clip(z[i, l], zp - climb, zp + climb), s.z_min_m, s.z_max_m))
            z[i, l] = zp
        h[i, -1] = h[i, -2] + (headings[i, -1] - headings[i, -2])
    return h, z


class Subproblem:
    """The convex subproblem of one scenario, compiled once (CVXPY DPP)."""

    def __init__(self, s: m.Scenario, opt: Options):
        self.s, self.opt = s, opt
        n, mm, length = len(s.uavs), len(s.nodes), s.slots
        if length < 2:
            raise m.ScenarioError(f"{s.path}: mission.slots: the SCA peer needs at least 2")
        self.pairs = m.pairs_of(n)
        lower = np.tril(np.ones((length, length - 1)), -1)  # row l (slot l+1) sums theta_1..theta_l
        self.th = [cp.Variable(length - 1, name=f"theta_{i}") for i in range(n)]
        self.P = [cp.Variable((length, 3), name=f"p_{i}") for i in range(n)]
        par = lambda shape, **kw: cp.Parameter(shape, **kw)  # noqa: E731
        self.ax = [par(length) for _ in range(n)]
        self.ay = [par(length) for _ in range(n)]
        self.gx = [par(length - 1) for _ in range(n)]
        self.gy = [par(length - 1) for _ in range(n)]
        self.th_start = [par(()) for _ in range(n)]
        self.z_start = [par(()) for _ in range(n)]
        self.th_lo = [par(length - 1) for _ in range(n)]
        self.th_hi = [par(length - 1) for _ in range(n)]
        self.z_lo = [par(length) for _ in range(n)]
        self.z_hi = [par(length) for _ in range(n)]
        self.grad = [par((length, 3)) for _ in range(n)]
        self.snr_w = [[par((length, 3), nonneg=True) for _ in range(mm)] for _ in range(n)]
        self.snr_rhs = [par(length) for _ in range(mm)]
        self.sep_e = [par((length, 3)) for _ in self.pairs]
        self.mean_u = [[par((length, 3)) for _ in range(mm)] for _ in range(n)]
        self.mean_rhs = [[par(()) for _ in range(mm)] for _ in range(n)]
        self.s10 = cp.Variable((mm, length), nonneg=True)
        self.s11 = cp.Variable((max(len(self.pairs), 1), length), nonneg=True)
        self.s12 = cp.Variable((n, mm), nonneg=True)
        cons = []
        for i, u in enumerate(s.uavs):
            th, P = self.th[i], self.P[i]
            turn, climb = u.turn_rate_rps * s.slot_s, u.climb_rate_mps * s.slot_s
            # (13) with continuous controls, cos/sin linearised at the iterate's headings
            cons += [P[:, 0] == self.ax[i] + lower @ cp.multiply(self.gx[i], th)]
            cons += [P[:, 1] == self.ay[i] + lower @ cp.multiply(self.gy[i], th)]
            cons += [cp.abs(th[0] - self.th_start[i]) <= turn]  # |u_0| <= U tau
            if length > 2:
                cons += [cp.abs(cp.diff(th)) <= turn]  # |u_l| <= U tau
            unit_climb = climb / opt.length_unit_m
            cons += [cp.abs(P[0, 2] - self.z_start[i]) <= unit_climb]  # |w_0| <= W tau
            cons += [cp.abs(cp.diff(P[:, 2])) <= unit_climb]  # |w_l| <= W tau
            # Z_min <= z <= Z_max and the trust region, folded into one box per slot
            cons += [P[:, 2] >= self.z_lo[i], P[:, 2] <= self.z_hi[i]]
            cons += [th >= self.th_lo[i], th <= self.th_hi[i]]
        for j in range(mm):
            q = s.nodes[j] / opt.length_unit_m
            # (10) from below: sum_i (A - B*|p_i - q_j|^2)/C' >= 1 - slack, i.e. |x_l|^2 <= t_l with
            # x_l = (sqrt(B_i/C')*(p_il - q_j))_i and t = sum_i A/C' - 1 + slack, as one cone per
            # slot: |(2*x_l, 1 - t_l)| <= 1 + t_l
            x = cp.hstack([cp.multiply(self.snr_w[i][j], self.P[i] - q[None, :]) for i in range(n)])
            t = self.snr_rhs[j] + self.s10[j]
            cons += [cp.norm(cp.hstack([2 * x, cp.reshape(1 - t, (length, 1), order="C")]), 2, axis=1) <= 1 + t]
        for k, (i, h) in enumerate(self.pairs):
            # (11): <e0, p_i - p_h>/d' >= 1 - slack
            cons += [cp.sum(cp.multiply(self.sep_e[k], self.P[i] - self.P[h]), axis=1) >= 1 - self.s11[k]]
        for i in range(n):
            for j in range(mm):
                # (12): (1/(L D')) sum_l <u0_l, p_l - q_j> >= 1 - slack
                cons += [cp.sum(cp.multiply(self.mean_u[i][j], self.P[i])) >= self.mean_rhs[i][j] - self.s12[i, j]]
        gain = sum(cp.sum(cp.multiply(self.grad[i], self.P[i])) for i in range(n))  # (9), sign-fixed and linearised
        penalty = cp.sum(self.s10) + cp.sum(self.s12) + (cp.sum(self.s11) if self.pairs else 0)
        self.rho = cp.Parameter(nonneg=True, value=opt.penalty)
        self.problem = cp.Problem(cp.Maximize(gain - self.rho * penalty), cons)
        assert self.problem.is_dpp(), "the SCA subproblem must be DPP so that it compiles once"

    def _set(self, start: m.State, it: Iterate, radius: float, first_step: int) -> np.ndarray:
        """Set every parameter at the iterate; returns the gradient (N, L, 3) of the surrogate."""
        s, opt = self.s, self.opt
        n, length = len(s.uavs), s.slots
        unit = opt.length_unit_m
        p0 = it.positions
        pfull = m.with_start(start, p0)
        lower = np.tril(np.ones((length, length - 1)), -1)
        grads = np.zeros((n, length, 3))
        for i, u in enumerate(s.uavs):
            step = u.speed_mps * s.slot_s
            th0 = it.headings[i, 1:length]
            gx, gy = -step * np.sin(th0), step * np.cos(th0)
            self.gx[i].value, self.gy[i].value = gx / unit, gy / unit
            self.ax[i].value = (p0[i, :, 0] - lower @ (gx * th0)) / unit
            self.ay[i].value = (p0[i, :, 1] - lower @ (gy * th0)) / unit
            self.th_start[i].value = start.heading_rad[i]
            self.z_start[i].value = start.position_m[i, 2] / unit
            self.th_lo[i].value, self.th_hi[i].value = th0 - radius, th0 + radius
            rz = radius * opt.altitude_per_rad_m
            self.z_lo[i].value = np.maximum(s.z_min_m, it.altitudes[i] - rz) / unit
            self.z_hi[i].value = np.minimum(s.z_max_m, it.altitudes[i] + rz) / unit
            # (9): sum_j sum_l (1/D_i)(eta*sa_l*(alpha_l - alpha_{l-1}) + sd_l*(d_l - d_{l-1})),
            # sa, sd the signs of the iterate's differences; its gradient in p_l (l = 1..L)
            # collects slot l's term and, with the opposite sign, slot l+1's.
            for j, q in enumerate(s.nodes):
                v = pfull[i] - q  # node j -> UAV i, slots 0..L
                d = np.linalg.norm(v, axis=1)
                rho = np.hypot(v[:, 1], v[:, 2])
                alpha = np.arctan2(rho, v[:, 0])
                sa = np.sign(np.diff(alpha))
                sd = np.sign(np.diff(d))
                wa = sa - np.append(sa[1:], 0.0)  # coefficient of alpha_l, l = 1..L
                wd = sd - np.append(sd[1:], 0.0)
                vv, dd, rr = v[1:], d[1:], rho[1:]
                grad_alpha = np.stack(
                    (-rr / dd**2, vv[:, 0] * vv[:, 1] / (rr * dd**2), vv[:, 0] * vv[:, 2] / (rr * dd**2)), axis=1
                )
                grad_d = vv / dd[:, None]
                grads[i] += (s.eta * wa[:, None] * grad_alpha + wd[:, None] * grad_d) / u.mean_distance_min_m
            self.grad[i].value = grads[i] * unit
        a = s.path_loss_exponent
        c = np.array([s.threshold_linear(first_step + l) for l in range(length)]) * 10.0 ** (opt.snr_margin_db / 10.0)
        terms = m.snr_terms(s, p0)  # (N, M, L)
        sq = m.distances(s, p0) ** 2
        for j in range(len(s.nodes)):
            # t(s) = G*s^(-a/2) is convex in s = d^2, so t(s) >= t(s0) + t'(s0)(s - s0) = A - B*s
            # with A = (1 + a/2)*t(s0), B = (a/2)*t(s0)/s0: (10) linearised from below.
            for i in range(n):
                b = (a / 2.0) * terms[i, j] / sq[i, j] / c * unit**2
                self.snr_w[i][j].value = np.repeat(np.sqrt(b)[:, None], 3, axis=1)
            self.snr_rhs[j].value = ((1.0 + a / 2.0) * terms[:, j, :]).sum(axis=0) / c - 1.0
        d_safe = s.d_safe_m + opt.distance_margin_m
        for k, (i, h) in enumerate(self.pairs):
            e = p0[i] - p0[h]
            self.sep_e[k].value = e / np.linalg.norm(e, axis=1)[:, None] / d_safe * unit  # (11)
        for i, u in enumerate(s.uavs):
            dmin = u.mean_distance_min_m + opt.distance_margin_m
            for j, q in enumerate(s.nodes):
                e = p0[i] - q
                radial = e / np.linalg.norm(e, axis=1)[:, None]
                self.mean_u[i][j].value = radial / (length * dmin) * unit  # (12)
                self.mean_rhs[i][j].value = 1.0 + float(np.sum(radial @ q)) / (length * dmin)
        return grads

    def solve(self, start: m.State, it: Iterate, radius: float, first_step: int, rho: float | None = None):
        """One subproblem: new controls (headings, altitudes) and the model's merit, or None."""
        grads = self._set(start, it, radius, first_step)
        self.rho.value = self.opt.penalty if rho is None else rho
        try:
            self.problem.solve(solver=self.opt.solver)
        except cp.error.SolverError:
            return None
        if self.problem.status not in ("optimal", "optimal_inaccurate"):
            return None
        n, length = len(self.s.uavs), self.s.slots
        headings = it.headings.copy()
        altitudes = np.empty((n, length))
        model_merit = it.objective
        for i in range(n):
            headings[i, 1:length] = self.th[i].value
            headings[i, length] = self.th[i].value[-1] + (it.headings[i, length] - it.headings[i, length - 1])
            p = self.P[i].value * self.opt.length_unit_m
            altitudes[i] = p[:, 2]
            model_merit += float(np.sum(grads[i] * (p - it.positions[i])))
        slack = self.s10.value.sum() + self.s12.value.sum() + (self.s11.value.sum() if self.pairs else 0.0)
        model_merit -= self.rho.value * float(slack)
        return headings, altitudes, model_merit


def optimise(sub: Subproblem, start: m.State, headings0: np.ndarray, altitudes0: np.ndarray, first_step: int) -> Result:
    """SCA from one start: trust-region iterations until the relative change of the merit of
    an accepted step falls below the tolerance (or the radius limit is hit); then, while the
    plan still breaks (10)-(12), rho grows and the iterations resume (within the iteration
    limit)."""
    s, opt = sub.s, sub.opt
    h0, z0 = project(s, start, headings0, altitudes0)
    rho = opt.penalty
    it = make_iterate(s, start, h0, z0, first_step, opt, rho)
    result = Result(best=it, iterations=0, accepted=0, converged=False, penalty=rho, history=[it.merit])
    while True:
        radius = opt.radius_rad
        converged = False
        while result.iterations < opt.max_iterations and radius >= opt.radius_min_rad:
            result.iterations += 1
            solved = sub.solve(start, it, radius, first_step, rho)
            if solved is None:
                radius *= 0.5
                continue
            headings, altitudes, model_merit = solved
            predicted = model_merit - it.merit
            # tolerances are relative to (9), not to the merit: at a large rho the merit's size is
            # the penalty's, and a tolerance on it would stop short of feasibility
            scale = max(abs(it.objective), 1e-9)
            if predicted <= opt.relative_tolerance * scale:
                converged = True  # the model sees no improvement left within the region
                break
            h, z = project(s, start, headings, altitudes)
            cand = make_iterate(s, start, h, z, first_step, opt, rho)
            ratio = (cand.merit - it.merit) / predicted
            if ratio >= opt.accept_ratio:
                change = abs(cand.merit - it.merit) / scale
                it = cand
                result.accepted += 1
                result.history.append(it.merit)
                if ratio >= opt.expand_ratio:
                    radius = min(2.0 * radius, opt.radius_max_rad)
                if change < opt.relative_tolerance:
                    converged = True
                    break
            else:
                radius *= 0.5
        result.converged = converged
        if it.violation == 0.0 or rho >= opt.penalty_max or result.iterations >= opt.max_iterations:
            break
        rho *= opt.penalty_growth
        it = with_penalty(it, rho)
    result.best = with_penalty(it, opt.penalty)  # merits of all results on one scale
    result.penalty = rho
    return result
