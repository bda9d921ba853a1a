//! The exact combination search over per-UAV candidates (item 4 of the [module docs](super)).

use super::{Cand, robust};
use crate::model::Model;
use crate::model::channel::{db_to_linear, linear_to_db};
#[cfg(doc)]
use crate::plan::candidates::score_checked;
use crate::plan::candidates::{Candidate, meets_outage, segment_separation_sq};
use crate::plan::certificate;

/// The exact combination search over per-UAV candidates.
pub(super) struct CombinationSearch<'a> {
    model: &'a Model,
    sets: &'a [Vec<Cand>],
    /// Linear thresholds per slot, with a relative slack so pruning never cuts a feasible
    /// combination (the final check is exact).
    plan_min: Vec<f64>,
    cert_min: f64,
    certify: bool,
    /// suffix[i]: Σ over UAVs ≥ i of the largest SNR term per (slot, node), and of the (9) terms.
    snr_suffix: Vec<Vec<f64>>,
    cert_suffix: Vec<Vec<f64>>,
    obj_suffix: Vec<f64>,
    /// (11) cache, one row per candidate (candidate a of UAV i is number `offsets[i] + a`):
    /// one cell per candidate of the UAVs before i, 0 unknown, 1 compatible, 2 not. A row is
    /// allocated when the search first checks its candidate, so candidates never tried cost
    /// nothing: the search touches few of them, while all rows together would hold
    /// Σ_i |cands_i|·Σ_{h<i} |cands_h| cells.
    pub(super) compat: Vec<Vec<u8>>,
    /// offsets[h]: the candidates of UAVs before h, for numbering all candidates.
    pub(super) offsets: Vec<usize>,
    thresholds_db: &'a [f64],
    cert_db: f64,
    pub(super) nodes_used: u64,
    budget: u64,
    pub(super) best: Option<(f64, Vec<usize>)>,
    /// Robust acceptance: each UAV's fallback candidate; (11) then holds for every pair in all
    /// four cases of flying its candidate or its fallback ([`robust::four_cases`]).
    pub(super) fallback: Option<Vec<usize>>,
}

impl<'a> CombinationSearch<'a> {
    pub(super) fn new(
        model: &'a Model,
        sets: &'a [Vec<Cand>],
        thresholds_db: &'a [f64],
        cert_db: f64,
        certify: bool,
        budget: u64,
    ) -> Self {
        let n = sets.len();
        let lm = thresholds_db.len() * model.nodes.len();
        let m = model.nodes.len();
        let mut snr_suffix = vec![vec![0.0; lm]; n + 1];
        let mut cert_suffix = vec![vec![0.0; m]; n + 1];
        // Past the last UAV, what the UAVs outside the model add at least.
        if model.background.is_some() {
            cert_suffix[n] = (0..m).map(|j| model.background_snr(j)).collect();
            snr_suffix[n] = cert_suffix[n].iter().copied().cycle().take(lm).collect();
        }
        let mut obj_suffix = vec![0.0; n + 1];
        for i in (0..n).rev() {
            let usable = sets[i].iter().filter(|c| Self::usable(c, certify));
            let mut best_snr = vec![0.0f64; lm];
            let mut best_cert = vec![0.0f64; m];
            let mut best_obj = f64::NEG_INFINITY;
            for c in usable {
                for (b, s) in best_snr.iter_mut().zip(&c.path.snr_low) {
                    *b = b.max(*s);
                }
                for (b, s) in best_cert.iter_mut().zip(&c.cert_snr) {
                    *b = b.max(*s);
                }
                best_obj = best_obj.max(c.path.objective);
            }
            snr_suffix[i] = best_snr.iter().zip(&snr_suffix[i + 1]).map(|(a, b)| a + b).collect();
            cert_suffix[i] = best_cert.iter().zip(&cert_suffix[i + 1]).map(|(a, b)| a + b).collect();
            obj_suffix[i] = best_obj + obj_suffix[i + 1];
        }
        let slack = 1.0 - 1e-9;
        let plan_min = thresholds_db.iter().flat_map(|c| std::iter::repeat_n(db_to_linear(*c) * slack, m)).collect();
        let offsets: Vec<usize> = std::iter::once(0)
            .chain(sets.iter().scan(0, |acc, s| {
                *acc += s.len();
                Some(*acc)
            }))
            .collect();
        Self {
            model,
            sets,
            plan_min,
            cert_min: db_to_linear(cert_db) * slack,
            certify,
            snr_suffix,
            cert_suffix,
            obj_suffix,
            compat: vec![Vec::new(); offsets[n]],
            offsets,
            thresholds_db,
            cert_db,
            nodes_used: 0,
            budget,
            best: None,
            fallback: None,
        }
    }

    /// Whether a candidate may take part: (12) on the path, and on its circle when certifying.
    pub(super) fn usable(c: &Cand, certify: bool) -> bool {
        c.path.mean_distance_margin_m >= 0.0
            && c.path.obstacle_clear
            && (!certify || (c.loiter.is_some() && c.cert_distance_ok))
    }

    /// (11) between candidate a of UAV i and candidate b of UAV h < i, from the cache, which
    /// computes it on first use.
    fn compatible(&mut self, i: usize, a: usize, h: usize, b: usize) -> bool {
        let (row, cell) = (self.offsets[i] + a, self.offsets[h] + b);
        if self.compat[row].is_empty() {
            self.compat[row] = vec![0; self.offsets[i]];
        }
        match self.compat[row][cell] {
            1 => return true,
            2 => return false,
            _ => {}
        }
        let ok = self.pair_ok(i, a, h, b);
        self.compat[row][cell] = if ok { 1 } else { 2 };
        ok
    }

    /// (11) between candidate a of UAV i and candidate b of UAV h < i at every instant: on the
    /// plan's segments and, when certifying, on the circles' chords (within their sagittas of
    /// the circles), with the circles kept apart by twice the certificate's deviation.
    pub(super) fn pair_ok(&self, i: usize, a: usize, h: usize, b: usize) -> bool {
        match &self.fallback {
            None => self.pair_ok_plain(i, a, h, b),
            Some(f) => robust::four_cases(|x, y| self.pair_ok_plain(i, x, h, y), a, b, f[i], f[h]),
        }
    }

    /// [`CombinationSearch::pair_ok`] for exactly these two candidates.
    fn pair_ok_plain(&self, i: usize, a: usize, h: usize, b: usize) -> bool {
        pair_ok(self.model, &self.sets[i][a], &self.sets[h][b], self.certify)
    }

    pub(super) fn run(&mut self) {
        let lm = self.plan_min.len();
        let m = self.model.nodes.len();
        let n = self.sets.len();
        // One SNR partial-sum buffer per depth, reused for every node at that depth.
        let mut snr = vec![0.0; (n + 1) * lm];
        let mut cert = vec![0.0; (n + 1) * m];
        let mut chosen = Vec::with_capacity(n);
        self.dfs(0, 0.0, &mut snr, &mut cert, &mut chosen);
    }

    /// Level `i`: `snr[i·LM..]` and `cert[i·M..]` hold the partial sums of UAVs 0..i. Every
    /// candidate tried counts against the budget.
    fn dfs(&mut self, i: usize, obj: f64, snr: &mut [f64], cert: &mut [f64], chosen: &mut Vec<usize>) {
        if i == self.sets.len() {
            self.accept(obj, chosen);
            return;
        }
        let (lm, m) = (self.plan_min.len(), self.model.nodes.len());
        for k in 0..self.sets[i].len() {
            if self.nodes_used >= self.budget {
                return;
            }
            self.nodes_used += 1;
            let c = &self.sets[i][k];
            if !Self::usable(c, self.certify) {
                continue;
            }
            // Candidates are in decreasing (9): once one cannot beat the best, none after can.
            if let Some((best, _)) = &self.best
                && obj + c.path.objective + self.obj_suffix[i + 1] <= *best
            {
                break;
            }
            if !(0..i).all(|h| self.compatible(i, k, h, chosen[h])) {
                continue;
            }
            let c = &self.sets[i][k];
            // Partial sums for level i + 1, stopping at the first (slot, node) where even the
            // best the remaining UAVs can add leaves (10) unmet.
            let (done, next) = snr.split_at_mut((i + 1) * lm);
            let (here, next) = (&done[i * lm..], &mut next[..lm]);
            let bound = &self.snr_suffix[i + 1];
            let mut ok = true;
            for e in 0..lm {
                let s = here[e] + c.path.snr_low[e];
                next[e] = s;
                if s + bound[e] < self.plan_min[e] {
                    ok = false; // (10)
                    break;
                }
            }
            if !ok {
                continue;
            }
            let (done, next) = cert.split_at_mut((i + 1) * m);
            let (here, next) = (&done[i * m..], &mut next[..m]);
            let bound = &self.cert_suffix[i + 1];
            for j in 0..m {
                next[j] = here[j] + c.cert_snr[j];
                if self.certify && next[j] + bound[j] < self.cert_min {
                    ok = false; // (10) on the circles
                    break;
                }
            }
            if !ok {
                continue;
            }
            chosen.push(k);
            let next_obj = obj + c.path.objective;
            self.dfs(i + 1, next_obj, snr, cert, chosen);
            chosen.pop();
        }
    }

    /// Checks a whole combination as the search would and, if it is feasible (and certified
    /// when certifying), makes it the incumbent.
    pub(super) fn try_incumbent(&mut self, chosen: &[usize]) -> bool {
        let n = chosen.len();
        let usable = chosen.iter().enumerate().all(|(i, &k)| Self::usable(&self.sets[i][k], self.certify));
        if !usable || !(0..n).all(|i| (0..i).all(|h| self.compatible(i, chosen[i], h, chosen[h]))) {
            return false;
        }
        let obj = chosen.iter().enumerate().map(|(i, &k)| self.sets[i][k].path.objective).sum();
        self.accept(obj, chosen);
        self.best.is_some()
    }

    /// A complete combination: the exact checks, then keep it if it improves (9).
    fn accept(&mut self, obj: f64, chosen: &[usize]) {
        if self.best.as_ref().is_some_and(|(b, _)| obj <= *b) {
            return;
        }
        let picks: Vec<&Cand> = chosen.iter().enumerate().map(|(i, &k)| &self.sets[i][k]).collect();
        if combination_ok(self.model, &picks, self.thresholds_db, self.cert_db, self.certify) {
            self.best = Some((obj, chosen.to_vec()));
        }
    }
}

/// (11) between two UAVs' candidates at every instant: on the plan's segments and, when
/// certifying, on the circles' chords (within their sagittas of the circles), with the circles
/// kept apart by twice the certificate's deviation ([`certificate::circles_apart`]).
pub(super) fn pair_ok(model: &Model, ca: &Cand, cb: &Cand, certify: bool) -> bool {
    let d_safe = model.d_safe_m;
    let mut ok = segment_separation_sq(&ca.path, &cb.path) >= d_safe * d_safe; // (5), (11)
    if ok && certify {
        ok = match (&ca.loiter, &cb.loiter) {
            (Some(la), Some(lb)) => certificate::circles_apart(model, la, ca.sagitta_m, lb, cb.sagitta_m),
            _ => false,
        };
    }
    ok
}

/// The exact checks of a whole combination (one candidate per UAV, in team order) that are not
/// per candidate or per pair: (10) at every instant, the outage criterion, and, when
/// certifying, (10) on every point of the terminal circles. Callers check (11) for every pair
/// ([`pair_ok`], the closest approach over each segment, slot instants included) and (12) and
/// obstacles for every candidate.
pub(super) fn combination_ok(
    model: &Model,
    picks: &[&Cand],
    thresholds_db: &[f64],
    cert_db: f64,
    certify: bool,
) -> bool {
    let paths: Vec<&Candidate> = picks.iter().map(|c| &c.path).collect();
    if !eavesdrops(model, thresholds_db, &paths) || !meets_outage(model, thresholds_db, &paths) {
        return false;
    }
    !certify
        || (0..model.nodes.len()).all(|j| {
            let background = model.background.is_some().then(|| model.background_snr(j));
            let terms: Vec<f64> = picks.iter().map(|c| c.cert_snr[j]).chain(background).collect();
            certificate::node_hears(model, cert_db, &terms) // (10), (O8) on every circle point
        })
}

/// (10) at every instant: the sum of the terms bounding each UAV's SNR over each slot
/// (`snr_low`, which is at most its terms at the slot's ends) reaches C, judged in dB as
/// [`score_checked`] judges it. Far from the threshold the linear sum decides alone.
pub(super) fn eavesdrops(model: &Model, thresholds_db: &[f64], paths: &[&Candidate]) -> bool {
    let m = model.nodes.len();
    // Summed in team order, one UAV after another: the same sums as UAV by UAV per entry.
    // Starting from what the UAVs outside the model add at least.
    let mut f: Vec<f64> = (0..thresholds_db.len() * m).map(|e| model.background_snr(e % m)).collect();
    for p in paths {
        f.iter_mut().zip(&p.snr_low).for_each(|(f, s)| *f += s); // (3) bounded over the slot
    }
    thresholds_db.iter().enumerate().all(|(l, c_db)| {
        let c = db_to_linear(*c_db);
        f[l * m..(l + 1) * m]
            .iter()
            .all(|&f| f > c * (1.0 + 1e-9) || (f >= c * (1.0 - 1e-9) && linear_to_db(f) - c_db >= 0.0)) // (4), (10)
    })
}
