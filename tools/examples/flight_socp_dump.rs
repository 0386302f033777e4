//! Debug aid: flies a scenario with the embedded solver and writes every conic problem it
//! does not end as `Solved` as a CBF file, to replay with `tools socp --cbf FILE --solver
//! both` or `ipm_profile`.
//! `cargo run --release -p tools --example flight_socp_dump -- DIR [--scenario FILE]
//! [--clarabel | --no-closed-form] [KEY=VALUE ...]`, e.g. `... -- /tmp/k64 guidance.nodes=64`
//! (the built-in default scenario when no file is given). `--clarabel` flies Clarabel
//! instead, to compare the status tallies (its problems are written but not replayed);
//! `--no-closed-form` flies the embedded solver with its cone blocks eliminated
//! (`IpmSolver::set_cone_closed_form(false)`, replays included). The last line tallies the
//! solves by status, the warm starts and the iterations over the flight.
#![allow(clippy::unwrap_used, clippy::expect_used)]
use fsw::guidance::Scvx;
use fsw::solver::{
    ClarabelSolver, ConicProblem, ConicSolver, ProblemError, SolveInfo, SolveStatus,
};
use sil::fly_cmd::{EmbeddedSolver, load_scenario};
use std::path::PathBuf;

/// The solver flown.
enum Backend {
    Embedded(Box<EmbeddedSolver>),
    Clarabel(ClarabelSolver),
}

/// The SIL embedded solver (or Clarabel), writing the problems it does not solve to `dir`.
struct Dumping {
    inner: Backend,
    /// Replays each written file on a fresh embedded solver (not for Clarabel).
    replay: bool,
    /// The embedded solver's closed-form cone blocks (for the replays too).
    closed_form: bool,
    dir: PathBuf,
    calls: usize,
    /// How many solves ended with each status, printed at the end of the flight.
    tally: std::sync::Arc<std::sync::Mutex<std::collections::BTreeMap<String, usize>>>,
}

impl ConicSolver for Dumping {
    fn solve(
        &mut self,
        problem: &ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        // The hint the solver may warm-start from, kept for the replay.
        let hint = (x.to_vec(), s.to_vec(), z.to_vec());
        let (r, numerics) = match &mut self.inner {
            Backend::Embedded(e) => (e.solve(problem, x, s, z), e.numerics()),
            Backend::Clarabel(c) => (c.solve(problem, x, s, z), Default::default()),
        };
        if let Ok(info) = &r {
            let mut tally = self.tally.lock().unwrap();
            *tally.entry(format!("{:?}", info.status)).or_default() += 1;
            // The iterations, summed over the flight's solves.
            *tally.entry("iterations".to_string()).or_default() += info.iterations as usize;
            // The embedded solver's warm starts, and the warm attempts it repeated cold.
            for (key, on) in [
                ("warm_started", numerics.warm_started),
                ("warm_discarded", numerics.warm_discarded),
            ] {
                if on {
                    *tally.entry(key.to_string()).or_default() += 1;
                }
            }
            drop(tally);
            if info.status != SolveStatus::Solved {
                let name = format!("socp_{:04}_{:?}.cbf", self.calls, info.status);
                let text = tools::socp::cbf::write(problem).expect("CBF of a valid problem");
                std::fs::write(self.dir.join(&name), &text).expect("writing the CBF file");
                if !self.replay {
                    println!("{name}: {} iterations", info.iterations);
                    self.calls += 1;
                    return r;
                }
                // The file must reproduce the in-flight solve: read it back and solve it on
                // a fresh solver from the same hint (the status, iterations and objective
                // bits must agree).
                let back = tools::socp::cbf::parse(&text).expect("the CBF just written");
                let (mut x2, mut s2, mut z2) = hint;
                let mut fresh = Box::new(EmbeddedSolver::new());
                fresh.set_cone_closed_form(self.closed_form);
                let again = fresh
                    .solve(&back.view(), &mut x2, &mut s2, &mut z2)
                    .expect("the file's problem is valid");
                let same = again.status == info.status
                    && again.iterations == info.iterations
                    && again.objective.to_bits() == info.objective.to_bits();
                println!(
                    "{name}: {} iterations, reproduced from the file: {}",
                    info.iterations,
                    if same { "yes" } else { "NO" }
                );
            }
        }
        self.calls += 1;
        r
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(
        args.next()
            .expect("usage: flight_socp_dump DIR [--scenario FILE] [KEY=VALUE ...]"),
    );
    std::fs::create_dir_all(&dir).unwrap();
    let mut file = None;
    let mut clarabel = false;
    let mut closed_form = true;
    let mut sets = Vec::new();
    while let Some(a) = args.next() {
        if a == "--clarabel" {
            clarabel = true;
        } else if a == "--no-closed-form" {
            closed_form = false;
        } else if a == "--scenario" {
            file = Some(PathBuf::from(args.next().expect("--scenario needs a file")));
        } else {
            sets.push(a);
        }
    }
    let sc = load_scenario(file.as_deref(), &sets).unwrap();
    let flight = sil::setup::from_scenario(&sc).unwrap();
    let g = flight.guidance;
    let d = dir.clone();
    let tally = std::sync::Arc::new(std::sync::Mutex::new(std::collections::BTreeMap::new()));
    let t = tally.clone();
    let record = sil::flight::fly_built(&flight.setup, move || {
        (
            Scvx::new(g),
            Dumping {
                inner: if clarabel {
                    Backend::Clarabel(ClarabelSolver::default())
                } else {
                    let mut e = Box::new(EmbeddedSolver::new());
                    e.set_cone_closed_form(closed_form);
                    Backend::Embedded(e)
                },
                replay: !clarabel,
                closed_form,
                dir: d,
                calls: 0,
                tally: t,
            },
        )
    })
    .unwrap();
    let s = &record.summary;
    println!(
        "landing error {} m, guidance {} solves, {} failures",
        s.landing_error_m, s.guidance.solves, s.guidance.failures
    );
    println!("solver statuses: {:?}", tally.lock().unwrap());
}
