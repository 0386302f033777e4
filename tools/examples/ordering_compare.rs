//! Measurement aid: what the embedded solver's ordering (exact minimum degree, ties to the
//! highest index) costs against AMD, Clarabel's ordering, on the KKT pattern of CBF problems.
//! For each file: `nnz(L)` and the multiply-adds of one factorisation (`tools::socp::fill`)
//! for the solver's ordering (from its `requirement()`), AMD with and without aggressive
//! absorption, and the natural order.
//! `cargo run --release -p tools --example ordering_compare -- DIR/guidance_k50_00.cbf ...`
#![allow(clippy::unwrap_used)]
use fsw::solver::ConicSolver;
use tools::socp::fill::{Fill, amd_order, fill, kkt_upper_pattern};

fn main() {
    for f in std::env::args().skip(1) {
        let p = tools::socp::cbf::parse(&std::fs::read_to_string(&f).unwrap()).unwrap();
        let v = p.view();
        let cols = kkt_upper_pattern(&v);
        let mut e = Box::new(tools::socp::Embedded::new());
        let (mut x, mut s, mut z) = (vec![0.0; p.n], vec![0.0; p.m], vec![0.0; p.m]);
        let _ = e.solve(&v, &mut x, &mut s, &mut z);
        let r = e.requirement();
        let ours = Fill {
            nnz_l: r.nnz_l,
            flops: r.factor_flops,
        };
        let amd = fill(&cols, &amd_order(&cols, true).unwrap());
        let amd_plain = fill(&cols, &amd_order(&cols, false).unwrap());
        let natural = fill(&cols, &(0..cols.len()).collect::<Vec<_>>());
        println!("{f}: dim {}", cols.len());
        for (name, x) in [
            ("embedded (minimum degree)", ours),
            ("AMD (aggressive, Clarabel's)", amd),
            ("AMD (no aggressive absorption)", amd_plain),
            ("natural order", natural),
        ] {
            println!("  {name:32} nnz(L) {:>10}  flops {:>12}", x.nnz_l, x.flops);
        }
    }
}
