//! Profiling aid: repeated embedded setups (validation, KKT pattern, ordering, symbolic
//! factorisation) of CBF problems: each file in turn on one solver, so every setup is
//! done in full (the patterns differ) on a workspace already touched.
//! `cargo run --release -p tools --example setup_profile -- 50 DIR/a.cbf DIR/b.cbf`
#![allow(clippy::unwrap_used, clippy::expect_used)]
use fsw::solver::IpmSolver;
const USAGE: &str = "usage: setup_profile REPS A.cbf B.cbf [...] (two or more patterns)";
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let reps: usize = args
        .first()
        .and_then(|r| r.parse().ok())
        .filter(|&r| r > 0)
        .expect(USAGE);
    assert!(args.len() >= 3, "{USAGE}");
    let ps: Vec<_> = args[1..]
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f).unwrap_or_else(|e| panic!("{f}: {e}"));
            tools::socp::cbf::parse(&text).unwrap_or_else(|e| panic!("{f}: {e}"))
        })
        .collect();
    let mut e = Box::new(IpmSolver::<{ 1 << 18 }, { 1 << 18 }>::new());
    let mut ms = vec![f64::INFINITY; ps.len()];
    for _ in 0..reps {
        for (p, best) in ps.iter().zip(ms.iter_mut()) {
            let t0 = std::time::Instant::now();
            e.setup(&p.view()).unwrap();
            *best = best.min(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    for (f, m) in args[1..].iter().zip(&ms) {
        println!("{f}: fastest setup {m:.3} ms");
    }
}
