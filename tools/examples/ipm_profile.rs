//! Profiling aid: repeated embedded solves of one lean powered-descent SOCP (K from argv),
//! or of a CBF file (`tools socp --dump-guidance DIR` writes the guidance SOCPs).
//! `cargo run --release -p tools --example ipm_profile -- 50 200`
//! `cargo run --release -p tools --example ipm_profile -- DIR/guidance_k50_00.cbf 200`
//! The last line is a hash of the solution's bits (to check that a change is bit-identical).
//! It also prints the supernode statistics of the factor: count, widths (histogram), rows.
//! `AMALG=postorder,merge_width,zero_fraction[,min_flop_width]` (e.g. `AMALG=1,16,0.3`,
//! `AMALG=0,0,0`) sets the supernode partition rule instead of the default; without the
//! fourth value the supernodal factor is forced (`min_flop_width` 0; `inf` forces the scalar
//! one). `DENSE=seed,n,cones,q` profiles `tools::socp::problems::dense_socp` instead, and
//! `CLARABEL=1` also times the Clarabel adapter (setup + solve) on the same problem.
#![allow(clippy::unwrap_used)]
use fsw::solver::ipm::Amalgamation;
use fsw::solver::{ConicSolver, IpmSolver};
fn main() {
    let a: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    let cbf = std::env::args().nth(1).filter(|s| s.ends_with(".cbf"));
    // `K REPS` for the generated problem, `FILE.cbf REPS` for a file.
    let (k, reps) = if cbf.is_some() {
        (0, a.first().copied().unwrap_or(100))
    } else {
        (
            a.first().copied().unwrap_or(50),
            a.get(1).copied().unwrap_or(100),
        )
    };
    let p = match cbf {
        Some(f) => tools::socp::cbf::parse(&std::fs::read_to_string(f).unwrap()).unwrap(),
        None => match std::env::var("DENSE") {
            Ok(v) => {
                let d: Vec<usize> = v.split(',').map(|t| t.trim().parse().unwrap()).collect();
                tools::socp::problems::dense_socp(d[0] as u64, d[1], d[2], d[3])
            }
            Err(_) => tools::socp::problems::powered_descent_lean(k, 1),
        },
    };
    let mut e = Box::new(IpmSolver::<{ 1 << 18 }, { 1 << 18 }>::new());
    // The repetitions solve one problem: each from the cold start (a repetition would
    // otherwise warm-start from the previous one's solution).
    e.set_warm_start(false);
    if let Ok(v) = std::env::var("AMALG") {
        let f: Vec<f64> = v.split(',').map(|t| t.trim().parse().unwrap()).collect();
        e.set_amalgamation(Amalgamation {
            postorder: f[0] != 0.0,
            merge_width: f[1] as usize,
            zero_fraction: f[2],
            min_flop_width: f.get(3).copied().unwrap_or(0.0),
        });
    }
    let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
    let c0 = cpu_ns();
    let t0 = std::time::Instant::now();
    let mut it = 0;
    for _ in 0..reps {
        if let Ok(info) = e.solve(&p.view(), &mut x, &mut s, &mut z) {
            it = info.iterations;
        }
    }
    let cpu_ms = (cpu_ns() - c0) as f64 * 1e-6 / reps as f64;
    println!(
        "{:.3} ms per solve ({cpu_ms:.3} ms on the CPU), {it} iterations",
        t0.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
    if std::env::var("CLARABEL").is_ok() {
        use fsw::solver::{ClarabelSolver, SolverSettings};
        let c0 = cpu_ns();
        let mut it = 0;
        for _ in 0..reps {
            let mut c = ClarabelSolver::new(SolverSettings::default());
            if let Ok(info) = c.solve(&p.view(), &mut x, &mut s, &mut z) {
                it = info.iterations;
            }
        }
        let ms = (cpu_ns() - c0) as f64 * 1e-6 / reps as f64;
        println!("Clarabel adapter: {ms:.3} ms on the CPU per solve, {it} iterations");
    }
    println!("{:?}", e.requirement());
    let w: Vec<usize> = e.supernode_widths().collect();
    let mut hist = std::collections::BTreeMap::new();
    for &k in &w {
        let b = match k {
            1 => "1",
            2 => "2",
            3..=4 => "3-4",
            5..=8 => "5-8",
            9..=16 => "9-16",
            17..=32 => "17-32",
            _ => ">32",
        };
        let e = hist
            .entry((k.min(33).next_power_of_two(), b))
            .or_insert((0usize, 0usize));
        e.0 += 1;
        e.1 += k;
    }
    let cols: usize = w.iter().sum();
    print!(
        "{} supernodes over {cols} columns (mean width {:.2}); widths:",
        w.len(),
        cols as f64 / w.len().max(1) as f64
    );
    for ((_, b), (cnt, c)) in &hist {
        print!(" {b}: {cnt} ({c} cols)");
    }
    println!();
    // FNV-1a of the solution bits: equal hashes mean bit-identical results.
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for v in x.iter().chain(&s).chain(&z) {
        h = (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3);
    }
    println!("solution hash {h:016x}");
}

/// Time this thread has run on a CPU, in ns (`/proc/thread-self/schedstat`; 0 elsewhere):
/// less sensitive than wall time to the other processes of a shared machine.
fn cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}
