//! Benchmarks of the planning hot paths. Run with
//! `cargo bench -p umbra --features bench --bench planning`.

use divan::{Bencher, black_box};
use umbra::bench::{Replay, case, check, first_interval, paper_tree, placement_search, team, team_of};
use umbra::plan::{IntervalProblem, Rrt, RrtPaper};
use umbra::rng::Streams;
use umbra::scenario::PlannerKind;

fn main() {
    divan::main();
}

/// Tree growth at R = 5000 (Algorithm 1, Case 5's uav1).
#[divan::bench]
fn tree_growth_r5000(b: Bencher) {
    let s = case(5);
    b.bench(|| paper_tree(black_box(&s), 5000).len());
}

/// The floor: the same R queries and inserts in kiddo's k-d tree.
#[divan::bench]
fn floor_kiddo_r5000(b: Bencher) {
    let r = Replay::record(&case(5), 5000);
    b.bench(|| black_box(&r).run_kiddo());
}

/// The same replay on Umbra's index (kiddo with its overflow list).
#[divan::bench]
fn index_replay_r5000(b: Bencher) {
    let s = case(5);
    let r = Replay::record(&s, 5000);
    b.bench(|| black_box(&r).run_index());
}

/// Path selection and combination search, separately, for both RRT planners on Case 5.
mod phases {
    use super::*;

    #[divan::bench]
    fn rrt_paper_paths(b: Bencher) {
        let s = case(5);
        let start = s.start_states();
        let p = RrtPaper::new(&s).unwrap();
        b.bench(|| p.candidate_sets(&IntervalProblem::new(&s, &start, 0).unwrap(), &Streams::new(1)).unwrap().sizes());
    }

    #[divan::bench]
    fn rrt_paper_combinations(b: Bencher) {
        let s = case(5);
        let start = s.start_states();
        let p = RrtPaper::new(&s).unwrap();
        let problem = IntervalProblem::new(&s, &start, 0).unwrap();
        let sets = p.candidate_sets(&problem, &Streams::new(1)).unwrap();
        b.bench(|| p.choose(&sets, &problem, &Streams::new(1)).unwrap().claim.objective);
    }

    #[divan::bench]
    fn rrt_paths(b: Bencher) {
        let s = case(5);
        let start = s.start_states();
        let p = Rrt::new(&s).unwrap();
        b.bench(|| p.candidate_sets(&IntervalProblem::new(&s, &start, 0).unwrap(), &Streams::new(1)).unwrap().sizes());
    }

    #[divan::bench]
    fn rrt_combinations(b: Bencher) {
        let s = case(5);
        let start = s.start_states();
        let problem = IntervalProblem::new(&s, &start, 0).unwrap();
        let sets = Rrt::new(&s).unwrap().candidate_sets(&problem, &Streams::new(1)).unwrap();
        b.with_inputs(|| Rrt::new(&s).unwrap())
            .bench_local_refs(|p| p.choose(&sets, &problem, &Streams::new(1)).unwrap().claim.objective);
    }
}

/// One whole interval of each case for each planner (complete within 10⁵ nodes).
mod interval {
    use super::*;

    const CASES: [usize; 6] = [1, 2, 3, 4, 5, 6];

    #[divan::bench(args = CASES)]
    fn rrt(b: Bencher, n: usize) {
        let s = case(n);
        b.bench(|| first_interval(&s, PlannerKind::Rrt).unwrap().claim.objective);
    }

    #[divan::bench(args = CASES)]
    fn rrt_paper(b: Bencher, n: usize) {
        let s = case(n);
        b.bench(|| first_interval(&s, PlannerKind::RrtPaper).unwrap().claim.objective);
    }

    #[divan::bench(args = CASES)]
    fn random(b: Bencher, n: usize) {
        let s = case(n);
        b.bench(|| first_interval(&s, PlannerKind::Random).unwrap().claim.objective);
    }

    #[divan::bench(args = CASES, sample_count = 3, sample_size = 1)]
    fn complete(b: Bencher, n: usize) {
        let mut s = case(n);
        s.planner.search.budget_nodes = 100_000;
        b.bench(|| first_interval(&s, PlannerKind::Complete).unwrap().claim.objective);
    }
}

/// `umbra check`'s certified loiter-placement search, 20 UAVs (`umbra generate --uavs 20`).
#[divan::bench(sample_count = 10, sample_size = 1)]
fn placement_search_n20(b: Bencher) {
    let s = team(20);
    b.bench(|| placement_search(black_box(&s)).map(|p| p.snr_margin_db));
}

/// `umbra check` beside one interval of `umbra run` (planner rrt) on the same team of 200 UAVs
/// and 20 nodes (`umbra generate --uavs 200 --nodes 20`).
mod n200_m20 {
    use super::*;

    #[divan::bench(sample_count = 5, sample_size = 1)]
    fn check_analysis(b: Bencher) {
        let s = team_of(200, 20);
        b.bench(|| check(black_box(&s)).proofs.len());
    }

    #[divan::bench(sample_count = 5, sample_size = 1)]
    fn run_first_interval(b: Bencher) {
        let s = team_of(200, 20);
        b.bench(|| first_interval(black_box(&s), PlannerKind::Rrt).map(|p| p.claim.objective));
    }
}
