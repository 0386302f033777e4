//! Profiling aid: repeated embedded setups (validation, KKT pattern, ordering, symbolic
//! factorisation) of CBF problems: each file in turn on one solver, so every setup is
//! done in full (the patterns differ) on a workspace already touched.
//! `cargo run --release -p tools --example setup_profile -- 50 DIR/a.cbf DIR/b.cbf`
#![allow(clippy::unwrap_used)]
use fsw::solver::IpmSolver;
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let reps: usize = args[0].parse().unwrap();
    let ps: Vec<_> = args[1..]
        .iter()
        .map(|f| tools::socp::cbf::parse(&std::fs::read_to_string(f).unwrap()).unwrap())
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
