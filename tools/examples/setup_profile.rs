//! Profiling aid: repeated embedded setups (validation, KKT pattern, ordering, symbolic
//! factorisation) of CBF problems: each file in turn on one solver, so every setup is
//! done in full (the patterns differ) on a workspace already touched.
//! `cargo run --release -p tools --example setup_profile -- 50 DIR/a.cbf DIR/b.cbf`
use fsw::solver::IpmSolver;
use std::process::ExitCode;

const USAGE: &str = "usage: setup_profile REPS A.cbf B.cbf [...] (REPS > 0, two or more patterns)";

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("setup_profile: {e}");
            ExitCode::from(2)
        }
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let reps: usize = args
        .first()
        .and_then(|r| r.parse().ok())
        .filter(|&r| r > 0)
        .ok_or(USAGE)?;
    let files = args.get(1..).filter(|f| f.len() >= 2).ok_or(USAGE)?;
    let ps = files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f).map_err(|e| format!("{f}: {e}"))?;
            tools::socp::cbf::parse(&text).map_err(|e| format!("{f}: {e}"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut e = Box::new(IpmSolver::<{ 1 << 18 }, { 1 << 18 }>::new());
    let mut ms = vec![f64::INFINITY; ps.len()];
    for _ in 0..reps {
        for ((p, best), f) in ps.iter().zip(ms.iter_mut()).zip(files) {
            let t0 = std::time::Instant::now();
            e.setup(&p.view())
                .map_err(|err| format!("{f}: setup refused: {err}"))?;
            *best = best.min(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    for (f, m) in files.iter().zip(&ms) {
        println!("{f}: fastest setup {m:.3} ms");
    }
    Ok(())
}
