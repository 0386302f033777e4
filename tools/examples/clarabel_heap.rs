//! Heap that Clarabel uses on a conic problem, next to the embedded solver's workspace.
//!
//! `cargo run --release -p tools --example clarabel_heap -- FILE.cbf [FILE.cbf ...]`
//! (e.g. the `tools socp --dump-guidance DIR` files). For each problem it solves once with
//! Clarabel through the project's adapter (`ClarabelSolver`: setup and solve, as the
//! guidance pays it) and reports the peak of live heap bytes during that call above the
//! level before it, and the number of allocations; then it solves with the embedded solver
//! and reports `requirement().bytes()` (its whole workspace, exact) and the part the
//! iterations use.
//!
//! Heap statistics come from `dhat` (its counting allocator, in this measurement program only).
#![allow(clippy::unwrap_used)]
use fsw::solver::{ClarabelSolver, ConicSolver, IpmSolver, SolverSettings};

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

fn main() {
    let files: Vec<String> = std::env::args().skip(1).collect();
    if files.is_empty() {
        eprintln!("usage: clarabel_heap FILE.cbf [FILE.cbf ...]");
        std::process::exit(2);
    }
    println!(
        "file  n  m  clarabel_peak_bytes  clarabel_allocations  embedded_bytes  embedded_iteration_bytes"
    );
    let _profiler = dhat::Profiler::builder().testing().build();
    let mut e = Box::new(IpmSolver::<{ 1 << 18 }, { 1 << 18 }>::new());
    // It solves from the vectors Clarabel's solve wrote: cold starts, as in `tools socp`.
    e.set_warm_start(false);
    for f in &files {
        let p = tools::socp::cbf::parse(&std::fs::read_to_string(f).unwrap()).unwrap();
        let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
        let view = p.view();
        let mut cla = ClarabelSolver::new(SolverSettings::default());
        let before = dhat::HeapStats::get();
        let ic = cla.solve(&view, &mut x, &mut s, &mut z).unwrap();
        let after = dhat::HeapStats::get();
        // dhat's max_bytes is the peak since the start; the buffers live before the call
        // (the problem, x, s, z, the embedded solver's box) are below it throughout.
        let peak = after.max_bytes.saturating_sub(before.curr_bytes);
        let count = after.total_blocks - before.total_blocks;
        let ie = e.solve(&view, &mut x, &mut s, &mut z).unwrap();
        let r = e.requirement();
        println!(
            "{f}  {}  {}  {peak}  {count}  {}  {}   ({:?} / {:?})",
            p.n,
            p.m,
            r.bytes(),
            8 * r.f64_len + 4 * r.u32_len,
            ic.status,
            ie.status
        );
    }
}
