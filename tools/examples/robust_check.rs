//! Debug aid: the embedded solver's statuses over every problem family the tests use, plus
//! every CBF file under the directories given (e.g. the problems `flight_socp_dump` wrote).
//! Prints one line per family: problems, how many end `Solved`, the expected status or not,
//! total iterations, and the non-`Solved` ones by name. A quick way to compare solver
//! variants before running the test suite.
//! `cargo run --release -p tools --example robust_check -- [DIR ...]` (`RLV_ROBUST_EXTRA=N`,
//! N from 1 to 100, adds N × 6800 problems outside the tests' sample).
#![allow(clippy::unwrap_used, clippy::expect_used)]
use fsw::solver::ipm::Amalgamation;
use fsw::solver::{ConicSolver, IpmSolver, SolveInfo, SolveStatus};
use tools::socp::cbf::OwnedProblem;
use tools::socp::problems;

type Big = IpmSolver<{ 1 << 18 }, { 1 << 17 }>;

fn solve(solver: &mut Big, p: &OwnedProblem) -> SolveInfo {
    let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
    solver.solve(&p.view(), &mut x, &mut s, &mut z).unwrap()
}

struct Family {
    name: String,
    total: usize,
    expected: usize,
    iterations: u64,
    hash: u64,
    odd: Vec<String>,
}

impl Family {
    fn new(name: &str) -> Self {
        Family {
            name: name.into(),
            total: 0,
            expected: 0,
            iterations: 0,
            hash: 0xcbf2_9ce4_8422_2325,
            odd: Vec::new(),
        }
    }
    fn add(&mut self, tag: String, info: &SolveInfo, want: SolveStatus) {
        self.total += 1;
        self.iterations += u64::from(info.iterations);
        for b in info.objective.to_bits().to_le_bytes() {
            self.hash = (self.hash ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
        if info.status == want {
            self.expected += 1;
        } else {
            self.odd
                .push(format!("{tag}: {:?} ({} it)", info.status, info.iterations));
        }
    }
    fn print(&self) {
        println!(
            "{:<22} {:>5} problems, {:>5} as expected, {:>6} iterations, objectives {:016x}",
            self.name, self.total, self.expected, self.iterations, self.hash
        );
        for o in &self.odd {
            println!("    {o}");
        }
    }
}

/// Seeded random problems of kinds 0–2, the seeds `seeds` of each (the tests' sample is
/// `0..200`).
fn random(solver: &mut Big, f: &mut Family, seeds: std::ops::Range<u64>) {
    for kind in 0..3u32 {
        for seed in seeds.clone() {
            let g = problems::random_kkt(1000 * u64::from(kind) + seed, kind);
            let info = solve(solver, &g.problem);
            f.add(
                format!("kind {kind} seed {seed}"),
                &info,
                SolveStatus::Solved,
            );
        }
    }
}

/// Seeded primal-infeasible and unbounded problems, one of each per seed in `seeds` (the
/// tests' sample is `0..40`).
fn infeasible_unbounded(solver: &mut Big, f: &mut Family, seeds: std::ops::Range<u64>) {
    for seed in seeds {
        let info = solve(solver, &problems::infeasible(seed));
        f.add(
            format!("infeasible {seed}"),
            &info,
            SolveStatus::PrimalInfeasible,
        );
        let info = solve(solver, &problems::unbounded(seed));
        f.add(
            format!("unbounded {seed}"),
            &info,
            SolveStatus::DualInfeasible,
        );
    }
}

fn main() {
    let mut solver = Box::new(Big::new());
    let mut fams = Vec::new();

    let mut f = Family::new("random (600)");
    random(&mut solver, &mut f, 0..200);
    fams.push(f);

    let mut f = Family::new("random, supernodal");
    solver.set_amalgamation(Amalgamation {
        min_flop_width: 0.0,
        ..Amalgamation::DEFAULT
    });
    random(&mut solver, &mut f, 0..100);
    for k in [10usize, 30] {
        let info = solve(&mut solver, &problems::powered_descent(k, 1));
        f.add(format!("PD K = {k}"), &info, SolveStatus::Solved);
        let info = solve(&mut solver, &problems::powered_descent_qp(k, 1));
        f.add(format!("PD QP K = {k}"), &info, SolveStatus::Solved);
    }
    solver.set_amalgamation(Amalgamation::DEFAULT);
    fams.push(f);

    let mut f = Family::new("infeasible/unbounded");
    infeasible_unbounded(&mut solver, &mut f, 0..40);
    fams.push(f);

    let mut f = Family::new("powered descent");
    for k in [10usize, 30, 50] {
        for seed in 1..=2u64 {
            let info = solve(&mut solver, &problems::powered_descent(k, seed));
            f.add(
                format!("PD K = {k} seed {seed}"),
                &info,
                SolveStatus::Solved,
            );
            let info = solve(&mut solver, &problems::powered_descent_qp(k, seed));
            f.add(
                format!("PD QP K = {k} seed {seed}"),
                &info,
                SolveStatus::Solved,
            );
        }
    }
    fams.push(f);

    // `RLV_ROBUST_EXTRA=N` (N = 1 to 100): N × 6000 further random problems (seeds from
    // 100 000, outside the tests' sample) and N × 400 infeasible and N × 400 unbounded ones
    // (seeds from 100), the sample docs/solver.md compares solver variants on (about 2.6 s
    // per unit of N).
    if let Some(v) = std::env::var_os("RLV_ROBUST_EXTRA") {
        let scale = match v.to_str().and_then(|t| t.parse::<u64>().ok()) {
            Some(k @ 1..=100) => k,
            _ => {
                eprintln!(
                    "robust_check: RLV_ROBUST_EXTRA must be an integer from 1 to 100, got {v:?}"
                );
                std::process::exit(2);
            }
        };
        let mut f = Family::new(&format!("random, extra {}", 6000 * scale));
        random(&mut solver, &mut f, 100_000..100_000 + 2000 * scale);
        fams.push(f);
        let mut f = Family::new(&format!("infeas/unbd, extra {}", 800 * scale));
        infeasible_unbounded(&mut solver, &mut f, 100..100 + 400 * scale);
        fams.push(f);
    }

    for dir in std::env::args().skip(1) {
        let mut files: Vec<_> = walk(std::path::Path::new(&dir));
        files.sort();
        let mut f = Family::new(&dir);
        for path in files {
            let text = std::fs::read_to_string(&path).unwrap();
            let p = tools::socp::cbf::parse(&text).unwrap();
            let info = solve(&mut solver, &p);
            // A file named after a status other than an infeasibility should be solved.
            let name = path.display().to_string();
            let want = if name.contains("PrimalInfeasible") {
                SolveStatus::PrimalInfeasible
            } else {
                SolveStatus::Solved
            };
            f.add(name, &info, want);
        }
        fams.push(f);
    }
    for f in &fams {
        f.print();
    }
}

fn walk(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else if p.extension().is_some_and(|x| x == "cbf") {
            out.push(p);
        }
    }
    out
}
