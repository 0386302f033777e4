//! Unit tests of the embedded solver on small problems with analytic optima.
#![allow(clippy::unwrap_used)]

use super::*;
use crate::solver::CscMatrix;

type Small = IpmSolver<4096, 4096>;

fn solve(p: &ConicProblem<'_>) -> (SolveInfo, [f64; 8], [f64; 16], [f64; 16]) {
    let mut solver = Small::new();
    let (mut x, mut s, mut z) = ([0.0; 8], [0.0; 16], [0.0; 16]);
    let (n, m) = (p.n(), p.m());
    let info = solver
        .solve(p, &mut x[..n], &mut s[..m], &mut z[..m])
        .unwrap();
    (info, x, s, z)
}

#[test]
fn soc_unit_disc() {
    let a = CscMatrix {
        m: 3,
        n: 2,
        colptr: &[0, 1, 2],
        rowval: &[1, 2],
        nzval: &[1.0, 1.0],
    };
    let p = ConicProblem {
        p: None,
        c: &[1.0, 1.0],
        a,
        b: &[1.0, 0.0, 0.0],
        cones: &[Cone::SecondOrder(3)],
    };
    let (info, x, _, _) = solve(&p);
    assert_eq!(info.status, SolveStatus::Solved);
    let e = -core::f64::consts::FRAC_1_SQRT_2;
    assert!((x[0] - e).abs() < 1e-7 && (x[1] - e).abs() < 1e-7, "{x:?}");
    assert!((info.objective + core::f64::consts::SQRT_2).abs() < 1e-7);
    assert!(info.iterations > 0 && info.iterations < 30);
}

/// min −x₀ − 2x₁ s.t. x₀ + x₁ = 1, x ≥ 0 → x = (0, 1), objective −2.
#[test]
fn lp_with_equality() {
    // Rows: 0: x0 + x1 = 1 (zero cone); 1,2: −x ≤ 0 (s = x ≥ 0).
    let a = CscMatrix {
        m: 3,
        n: 2,
        colptr: &[0, 2, 4],
        rowval: &[0, 1, 0, 2],
        nzval: &[1.0, -1.0, 1.0, -1.0],
    };
    let p = ConicProblem {
        p: None,
        c: &[-1.0, -2.0],
        a,
        b: &[1.0, 0.0, 0.0],
        cones: &[Cone::Zero(1), Cone::Nonnegative(2)],
    };
    let (info, x, s, z) = solve(&p);
    assert_eq!(info.status, SolveStatus::Solved);
    assert!((x[0]).abs() < 1e-7 && (x[1] - 1.0).abs() < 1e-7, "{x:?}");
    assert!((info.objective + 2.0).abs() < 1e-7);
    assert_eq!(s[0], 0.0);
    // Dual of the equality: y = 2 (c + Aᵀz = 0 → −2 + z0 − z2 = 0, z2 = 0).
    assert!((z[0] - 2.0).abs() < 1e-6, "{z:?}");
}

/// min ½‖x − (1, 2)‖² − const s.t. x₀ + x₁ ≤ 1 → x = (0, 1).
#[test]
fn qp_projection_onto_halfspace() {
    // P = I (upper), c = −(1, 2).
    let pm = CscMatrix {
        m: 2,
        n: 2,
        colptr: &[0, 1, 2],
        rowval: &[0, 1],
        nzval: &[1.0, 1.0],
    };
    let a = CscMatrix {
        m: 1,
        n: 2,
        colptr: &[0, 1, 2],
        rowval: &[0, 0],
        nzval: &[1.0, 1.0],
    };
    let p = ConicProblem {
        p: Some(pm),
        c: &[-1.0, -2.0],
        a,
        b: &[1.0],
        cones: &[Cone::Nonnegative(1)],
    };
    let (info, x, _, _) = solve(&p);
    assert_eq!(info.status, SolveStatus::Solved);
    assert!((x[0]).abs() < 1e-7 && (x[1] - 1.0).abs() < 1e-7, "{x:?}");
    // ½(0 + 1) − (0 + 2) = −1.5
    assert!((info.objective + 1.5).abs() < 1e-7, "{}", info.objective);
}

/// x ≥ 1 and x ≤ −1: primal infeasible.
#[test]
fn detects_primal_infeasibility() {
    // Rows: −x + s = −1 (x ≥ 1); x + s = −1 (x ≤ −1).
    let a = CscMatrix {
        m: 2,
        n: 1,
        colptr: &[0, 2],
        rowval: &[0, 1],
        nzval: &[-1.0, 1.0],
    };
    let p = ConicProblem {
        p: None,
        c: &[1.0],
        a,
        b: &[-1.0, -1.0],
        cones: &[Cone::Nonnegative(2)],
    };
    let (info, _, _, z) = solve(&p);
    assert_eq!(info.status, SolveStatus::PrimalInfeasible);
    // Certificate: Aᵀz = 0, bᵀz = −1, z ≥ 0.
    assert!((z[0] - z[1]).abs() < 1e-6 && z[0] > 0.0);
}

/// min −x s.t. x ≥ 0: unbounded (dual infeasible).
#[test]
fn detects_unboundedness() {
    let a = CscMatrix {
        m: 1,
        n: 1,
        colptr: &[0, 1],
        rowval: &[0],
        nzval: &[-1.0],
    };
    let p = ConicProblem {
        p: None,
        c: &[-1.0],
        a,
        b: &[0.0],
        cones: &[Cone::Nonnegative(1)],
    };
    let (info, x, _, _) = solve(&p);
    assert_eq!(info.status, SolveStatus::DualInfeasible);
    assert!(x[0] > 0.0);
}

#[test]
fn refuses_bad_input_and_small_workspace() {
    let a = CscMatrix {
        m: 3,
        n: 2,
        colptr: &[0, 1, 2],
        rowval: &[1, 2],
        nzval: &[1.0, 1.0],
    };
    let good = ConicProblem {
        p: None,
        c: &[1.0, 1.0],
        a,
        b: &[1.0, 0.0, 0.0],
        cones: &[Cone::SecondOrder(3)],
    };
    let mut solver = Small::new();
    let (mut x, mut s, mut z) = ([0.0; 2], [0.0; 3], [0.0; 3]);
    let bad = ConicProblem {
        cones: &[Cone::SecondOrder(2)],
        ..good
    };
    assert_eq!(
        solver.solve(&bad, &mut x, &mut s, &mut z),
        Err(ProblemError::ConeRowsMismatch { cone_rows: 2, m: 3 })
    );
    let nan = ConicProblem {
        c: &[f64::NAN, 1.0],
        ..good
    };
    assert_eq!(
        solver.solve(&nan, &mut x, &mut s, &mut z),
        Err(ProblemError::NonFinite(crate::solver::Matrix::C))
    );
    assert_eq!(
        solver.solve(&good, &mut x[..1], &mut s, &mut z),
        Err(ProblemError::OutputLength)
    );
    let mut tiny = IpmSolver::<16, 16>::new();
    assert!(matches!(
        tiny.solve(&good, &mut x, &mut s, &mut z),
        Err(ProblemError::WorkspaceTooSmall { .. })
    ));
    // The big solver still works after refusals, and reports its sizes.
    let info = solver.solve(&good, &mut x, &mut s, &mut z).unwrap();
    assert_eq!(info.status, SolveStatus::Solved);
    let req = solver.requirement();
    assert!(req.f64_len > 0 && req.nnz_l > 0 && req.bytes() <= Small::workspace_bytes());
}

/// The row indices and the ordering are stored in 16 bits, so `n + m` above [`MAX_SIZE`] is
/// refused at setup (before any index could wrap); a problem at the limit is not refused for
/// that reason, and neither is one with more KKT entries than 16 bits count (the KKT
/// pattern and the value maps are `u32`): only the workspace limits those.
#[test]
fn refuses_problems_beyond_sixteen_bit_indices() {
    extern crate std;
    use std::vec::Vec;
    let n = MAX_SIZE; // n + m = MAX_SIZE + 1 with one row.
    let colptr = std::vec![0usize; n + 1];
    let c = std::vec![1.0; n];
    let p = ConicProblem {
        p: None,
        c: &c,
        a: CscMatrix {
            m: 1,
            n,
            colptr: &colptr,
            rowval: &[],
            nzval: &[],
        },
        b: &[1.0],
        cones: &[Cone::Nonnegative(1)],
    };
    let mut solver = Small::new();
    let (mut x, mut s, mut z) = (std::vec![0.0; n], std::vec![0.0; 300], std::vec![0.0; 300]);
    assert_eq!(
        solver.solve(&p, &mut x, &mut s[..1], &mut z[..1]),
        Err(ProblemError::TooLarge {
            dim: MAX_SIZE + 1,
            max: MAX_SIZE
        })
    );
    // One variable fewer: n + m = MAX_SIZE passes the index check and meets the size check.
    let q = ConicProblem {
        c: &c[..n - 1],
        a: CscMatrix {
            n: n - 1,
            colptr: &colptr[..n],
            ..p.a
        },
        ..p
    };
    assert!(matches!(
        solver.solve(&q, &mut x[..n - 1], &mut s[..1], &mut z[..1]),
        Err(ProblemError::WorkspaceTooSmall { .. })
    ));
    // Small but dense: 300 x 300 entries in A, n + m = 600, nnz_kkt = 90 600 > MAX_SIZE. Not
    // an index problem: refused only because it does not fit this workspace, with the bytes
    // it needs (at least its KKT pattern and value maps, 4 bytes per entry). A solve of such
    // a problem is in `tools/tests/socp_vs_clarabel.rs`.
    let (nd, md) = (300usize, 300usize);
    let dense_ptr: Vec<usize> = (0..=nd).map(|j| j * md).collect();
    let dense_rows: Vec<usize> = (0..nd * md).map(|t| t % md).collect();
    let dense_vals = std::vec![1.0; nd * md];
    let cones = [Cone::Nonnegative(md)];
    let b = std::vec![1.0; md];
    let d = ConicProblem {
        p: None,
        c: &c[..nd],
        a: CscMatrix {
            m: md,
            n: nd,
            colptr: &dense_ptr,
            rowval: &dense_rows,
            nzval: &dense_vals,
        },
        b: &b,
        cones: &cones,
    };
    match solver.solve(&d, &mut x[..nd], &mut s, &mut z) {
        Err(ProblemError::WorkspaceTooSmall { needed, available }) => {
            assert_eq!(available, 8 * 4096);
            assert!(needed > 4 * (nd * md + nd + md), "{needed}");
        }
        other => panic!("dense problem: {other:?}"),
    }
}

/// Re-solving with the same pattern reuses the symbolic factorisation and gives the same
/// answer bit for bit; changing the values changes it.
#[test]
fn resolve_is_deterministic_and_uses_new_values() {
    let a = CscMatrix {
        m: 3,
        n: 2,
        colptr: &[0, 1, 2],
        rowval: &[1, 2],
        nzval: &[1.0, 1.0],
    };
    let p = ConicProblem {
        p: None,
        c: &[1.0, 1.0],
        a,
        b: &[1.0, 0.0, 0.0],
        cones: &[Cone::SecondOrder(3)],
    };
    let mut solver = Small::new();
    // The re-solves below reuse `s` and `z`: cold starts, so that they are comparable.
    solver.set_warm_start(false);
    let (mut x1, mut s, mut z) = ([0.0; 2], [0.0; 3], [0.0; 3]);
    let i1 = solver.solve(&p, &mut x1, &mut s, &mut z).unwrap();
    let mut x2 = [0.0; 2];
    let i2 = solver.solve(&p, &mut x2, &mut s, &mut z).unwrap();
    assert_eq!(x1[0].to_bits(), x2[0].to_bits());
    assert_eq!(i1.objective.to_bits(), i2.objective.to_bits());
    let p2 = ConicProblem {
        b: &[2.0, 0.0, 0.0],
        ..p
    };
    let i3 = solver.solve(&p2, &mut x2, &mut s, &mut z).unwrap();
    assert!((i3.objective + 2.0 * core::f64::consts::SQRT_2).abs() < 1e-7);
}

/// The setup's scratch lives in the float buffer (two `u32` per `f64`): a set-up that finds
/// the previous problem's floats there gives bit for bit what a fresh solver gives, the
/// integer workspace needs no more than the factor's structure, and the sizes reported
/// cover the scratch.
#[test]
fn setup_scratch_in_the_float_buffer_leaves_no_trace() {
    let disc = ConicProblem {
        p: None,
        c: &[1.0, 1.0],
        a: CscMatrix {
            m: 3,
            n: 2,
            colptr: &[0, 1, 2],
            rowval: &[1, 2],
            nzval: &[1.0, 1.0],
        },
        b: &[1.0, 0.0, 0.0],
        cones: &[Cone::SecondOrder(3)],
    };
    let lp = ConicProblem {
        p: None,
        c: &[-1.0, -2.0],
        a: CscMatrix {
            m: 3,
            n: 2,
            colptr: &[0, 2, 4],
            rowval: &[0, 1, 0, 2],
            nzval: &[1.0, -1.0, 1.0, -1.0],
        },
        b: &[1.0, 0.0, 0.0],
        cones: &[Cone::Zero(1), Cone::Nonnegative(2)],
    };
    let bits = |p: &ConicProblem<'_>, solver: &mut Small| {
        let (mut x, mut s, mut z) = ([0.0; 2], [0.0; 3], [0.0; 3]);
        let info = solver.solve(p, &mut x, &mut s, &mut z).unwrap();
        let mut out = [0u64; 9];
        for (o, v) in out
            .iter_mut()
            .zip(x.iter().chain(&s).chain(&z).chain([&info.objective]))
        {
            *o = v.to_bits();
        }
        (out, info.iterations)
    };
    let mut reused = Small::new();
    let first = bits(&disc, &mut reused);
    // The float buffer now holds the disc's iterates; the LP's set-up runs over them.
    let lp_reused = bits(&lp, &mut reused);
    assert_eq!(lp_reused, bits(&lp, &mut Small::new()));
    let req = reused.requirement();
    assert!(!req.supernodal);
    assert_eq!(
        req.u32_setup_len, req.u32_len,
        "no integer scratch beyond L's structure"
    );
    assert!(req.f64_setup_len > 0 && req.bytes() <= Small::workspace_bytes());
    // And back: the disc again, after the LP, is the disc of a fresh solver.
    assert_eq!(bits(&disc, &mut reused), first);
}

mod never_panics {
    use super::*;
    use proptest::prelude::*;

    fn values() -> impl Strategy<Value = f64> {
        prop_oneof![
            -10.0..10.0f64,
            Just(0.0),
            Just(1e12),
            Just(-1e-12),
            Just(f64::NAN),
            Just(f64::INFINITY)
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// Arbitrary (possibly invalid, degenerate, infeasible or unbounded) problems: the
        /// solver returns an error or a status, never panics, and never reports a usable
        /// status with non-finite output, with either factorisation.
        #[test]
        fn arbitrary_problems(
            n in 1usize..5,
            parts in proptest::collection::vec((0u8..3, 1usize..4), 1..4),
            dense in proptest::collection::vec(values(), 60),
            mask in proptest::collection::vec(any::<bool>(), 60),
            cb in proptest::collection::vec(values(), 20),
        ) {
            let cones: std::vec::Vec<Cone> = parts
                .iter()
                .map(|&(k, d)| match k {
                    0 => Cone::Zero(d),
                    1 => Cone::Nonnegative(d),
                    _ => Cone::SecondOrder(d),
                })
                .collect();
            let m: usize = cones.iter().map(|c| c.dim()).sum();
            let (mut colptr, mut rowval, mut nzval) = (std::vec![0usize], std::vec::Vec::new(), std::vec::Vec::new());
            for j in 0..n {
                for i in 0..m {
                    let k = (j * m + i) % 60;
                    if mask[k] {
                        rowval.push(i);
                        nzval.push(dense[k]);
                    }
                }
                colptr.push(rowval.len());
            }
            let a = CscMatrix { m, n, colptr: &colptr, rowval: &rowval, nzval: &nzval };
            let c: std::vec::Vec<f64> = (0..n).map(|i| cb[i % 20]).collect();
            let b: std::vec::Vec<f64> = (0..m).map(|i| cb[(i + 7) % 20]).collect();
            let p = ConicProblem { p: None, c: &c, a, b: &b, cones: &cones };
            // The default rule, then the supernodal factor forced.
            for forced in [false, true] {
                let mut solver = Small::new();
                if forced {
                    solver.set_amalgamation(Amalgamation { min_flop_width: 0.0, ..Amalgamation::DEFAULT });
                }
                let (mut x, mut s, mut z) = (std::vec![0.0; n], std::vec![0.0; m], std::vec![0.0; m]);
                if let Ok(info) = solver.solve(&p, &mut x, &mut s, &mut z) {
                    if info.status.is_usable() {
                        prop_assert!(x.iter().all(|v| v.is_finite()));
                        prop_assert!(info.objective.is_finite());
                    }
                }
            }
        }
    }
}

/// Degenerate shapes: no constraints at all (a pure QP, an unbounded LP) and no variables.
#[test]
fn degenerate_shapes() {
    degenerate_shapes_with(Small::new());
    // The same with the supernodal factor forced.
    let mut sn = Small::new();
    sn.set_amalgamation(Amalgamation {
        min_flop_width: 0.0,
        ..Amalgamation::DEFAULT
    });
    degenerate_shapes_with(sn);
}

fn degenerate_shapes_with(mut solver: Small) {
    let a0 = CscMatrix {
        m: 0,
        n: 1,
        colptr: &[0, 0],
        rowval: &[],
        nzval: &[],
    };
    let pm = CscMatrix {
        m: 1,
        n: 1,
        colptr: &[0, 1],
        rowval: &[0],
        nzval: &[2.0],
    };
    let qp = ConicProblem {
        p: Some(pm),
        c: &[-4.0],
        a: a0,
        b: &[],
        cones: &[],
    };
    let (mut x, mut s, mut z) = ([0.0; 1], [0.0; 0], [0.0; 0]);
    let info = solver.solve(&qp, &mut x, &mut s, &mut z).unwrap();
    assert_eq!(info.status, SolveStatus::Solved);
    assert!((x[0] - 2.0).abs() < 1e-7, "{x:?}");
    let lp = ConicProblem { p: None, ..qp };
    let info = solver.solve(&lp, &mut x, &mut s, &mut z).unwrap();
    assert!(!info.status.is_usable(), "{:?}", info.status);
    // No variables: feasibility of b ∈ K only.
    let an = CscMatrix {
        m: 2,
        n: 0,
        colptr: &[0],
        rowval: &[],
        nzval: &[],
    };
    let none = ConicProblem {
        p: None,
        c: &[],
        a: an,
        b: &[1.0, 2.0],
        cones: &[Cone::Nonnegative(2)],
    };
    let (mut x0, mut s2, mut z2) = ([0.0; 0], [0.0; 2], [0.0; 2]);
    let info = solver.solve(&none, &mut x0, &mut s2, &mut z2).unwrap();
    assert_eq!(info.status, SolveStatus::Solved);
    assert!((s2[0] - 1.0).abs() < 1e-7 && (s2[1] - 2.0).abs() < 1e-7);
}

/// The carved segments add up to the `const fn` sizes the documentation promises.
#[test]
fn layout_matches_const_fn_sizes() {
    let a = CscMatrix {
        m: 3,
        n: 2,
        colptr: &[0, 1, 2],
        rowval: &[1, 2],
        nzval: &[1.0, 1.0],
    };
    let p = ConicProblem {
        p: None,
        c: &[1.0, 1.0],
        a,
        b: &[1.0, 0.0, 0.0],
        cones: &[Cone::SecondOrder(3)],
    };
    let mut solver = Small::new();
    let (mut x, mut s, mut z) = ([0.0; 2], [0.0; 3], [0.0; 3]);
    solver.solve(&p, &mut x, &mut s, &mut z).unwrap();
    let lay = solver.layout;
    assert_eq!(lay.f64_lens().iter().sum::<usize>(), lay.f64_total());
    let req = solver.requirement();
    assert_eq!(
        req.f64_len,
        workspace_f64_len(lay.n, lay.m, lay.ncones, lay.nnz_a, lay.nnz_p, 0, lay.nnz_l)
    );
    // The scalar factor keeps no KKT values: they are written in place in `L` and `D`.
    assert!(!lay.supernodal);
    assert_eq!(lay.f64_lens()[0], 0);
    assert_eq!(
        req.u32_len,
        workspace_u32_len(
            lay.n,
            lay.m,
            lay.ncones,
            lay.nnz_a,
            lay.nnz_p,
            lay.nh,
            req.factor_u32_len,
            req.narrow_maps
        )
    );
    // A problem this small keeps its value maps in 16 bits.
    assert!(req.narrow_maps && lay.narrow_maps);
    // The integer views (`u16` arrays packed two per `u32`) take exactly the fixed part the
    // size functions count, so the factor's structure starts where `fixed_u32` says.
    let mut ibuf = [0u32; 256];
    let iw = IWs::carve(&mut ibuf, &lay);
    assert_eq!(256 - iw.tail.len(), lay.fixed_u32());
    assert_eq!(iw.perm.len(), lay.dim);
    assert_eq!(iw.iperm.len(), lay.dim);
    assert_eq!(iw.maps.len(), lay.nnz_a + lay.nnz_p + lay.n + lay.nh);
    assert_eq!(iw.maps.sections::<u16>()[MapSec::H as usize].len(), lay.nh);
    // The inverse ordering (in the solver's own workspace) is the ordering's inverse.
    let iw = IWs::carve(&mut solver.ibuf, &lay);
    for (k, &o) in iw.perm.iter().enumerate() {
        assert_eq!(iw.iperm[o as usize] as usize, k);
    }
}

/// The refinement's product (`kkt_mul`, formed from the problem data and the cone scaling)
/// is the product with the matrix the in-place factor receives (`load_kkt` through the value
/// maps into `L` and `D`), and both are `K` assembled densely from the data: `[P Âᵀ; Â −H]`
/// with `Â = E A D`, `H` = 0 (zero cone), `diag(w²)` (orthant), `η²(2wwᵀ − J)` (second-order
/// cones) or `I` at the initial point, without the static regularisation.
#[test]
fn refinement_product_is_the_matrix_the_in_place_factor_receives() {
    extern crate std;
    use std::vec::Vec;
    // n = 4; rows: zero (1), orthant (2), SOC(3), SOC(4): m = 10. Every row has entries.
    let pcol = [0usize, 1, 3, 4, 6];
    let prow = [0usize, 0, 1, 2, 1, 3];
    let pval = [2.0, 0.3, 1.5, 0.7, -0.2, 1.1];
    let mut acol = std::vec![0usize];
    let (mut arow, mut aval) = (Vec::new(), Vec::new());
    let mut rnd = super::testgen::uniform(17);
    for j in 0..4 {
        for i in 0..10 {
            if (i + j) % 3 != 1 || i == j {
                arow.push(i);
                aval.push(rnd() - 0.5);
            }
        }
        acol.push(arow.len());
    }
    let p = CscMatrix {
        m: 4,
        n: 4,
        colptr: &pcol,
        rowval: &prow,
        nzval: &pval,
    };
    let a = CscMatrix {
        m: 10,
        n: 4,
        colptr: &acol,
        rowval: &arow,
        nzval: &aval,
    };
    let cones = [
        Cone::Zero(1),
        Cone::Nonnegative(2),
        Cone::SecondOrder(3),
        Cone::SecondOrder(4),
    ];
    let b = [0.0, 1.0, 1.0, 2.0, 0.1, 0.2, 3.0, 0.1, -0.2, 0.3];
    let prob = ConicProblem {
        p: Some(p),
        c: &[1.0, -1.0, 0.5, 0.0],
        a,
        b: &b,
        cones: &cones,
    };
    let mut solver = Small::new();
    solver.setup(&prob).unwrap();
    let lay = solver.layout;
    assert!(!lay.supernodal);
    let (n, m, dim) = (lay.n, lay.m, lay.dim);
    let d: Vec<f64> = (0..n).map(|_| 0.5 + rnd()).collect();
    let e: Vec<f64> = (0..m).map(|_| 0.5 + rnd()).collect();
    let mut fw = FWs::carve(&mut solver.fbuf, &lay);
    let mut iw = IWs::carve(&mut solver.ibuf, &lay);
    let tail = core::mem::take(&mut iw.tail);
    let li = &tail[..lay.factor_u32()];
    for (wi, v) in fw.w.iter_mut().zip(0..) {
        *wi = if v == 3 || v == 6 { 30.0 } else { rnd() - 0.5 };
    }
    fw.eta[..lay.ncones].copy_from_slice(&[1.0, 1.0, 0.7, 1.9]);
    let reg = 1e-3;
    for identity in [true, false] {
        let mut st = State {
            lay,
            pr: &prob,
            settings: solver.settings,
            info: Info::default(),
            reg,
            d: &d,
            e: &e,
            cscale: 1.0,
            normb: 1.0,
            normq: 1.0,
            nreg: 0,
            rescued: 0,
            closed_cones: true,
            identity: !identity,
            numerics: Numerics::default(),
        };
        st.load_kkt(&mut fw, &iw, identity);
        assert_eq!(st.identity, identity);
        // Dense K in the original order, from the data.
        let mut kd = std::vec![std::vec![0.0f64; dim]; dim];
        for j in 0..n {
            for t in pcol[j]..pcol[j + 1] {
                kd[prow[t]][j] += pval[t];
                if prow[t] != j {
                    kd[j][prow[t]] += pval[t];
                }
            }
            for t in acol[j]..acol[j + 1] {
                let v = e[arow[t]] * aval[t] * d[j];
                kd[n + arow[t]][j] += v;
                kd[j][n + arow[t]] += v;
            }
        }
        for k in 0..lay.ncones {
            let c = cone_at(iw.cones, k);
            let e2 = fw.eta[k] * fw.eta[k];
            for r in c.rows() {
                for q in c.rows() {
                    let h = match (c.kind, identity) {
                        (Kind::Zero, _) => 0.0,
                        (_, true) => f64::from(u8::from(r == q)),
                        (Kind::Nonneg, false) => f64::from(u8::from(r == q)) * fw.w[r] * fw.w[r],
                        (Kind::Soc, false) => {
                            // J = diag(1, −1, …, −1).
                            let j = if r != q {
                                0.0
                            } else if r == c.start {
                                1.0
                            } else {
                                -1.0
                            };
                            e2 * (2.0 * fw.w[r] * fw.w[q] - j)
                        }
                    };
                    kd[n + r][n + q] -= h;
                }
            }
        }
        let v: Vec<f64> = (0..dim).map(|_| rnd() - 0.5).collect(); // permuted order
        // The product with the values the factor receives, read from L's slots (by
        // columns) and D.
        let ScalarParts { cp, ci, .. } = scalar_parts(li, dim, lay.nnz_l);
        let mut y_in = std::vec![0.0; dim];
        for c in 0..dim {
            let sg = if (iw.perm[c] as usize) < n { 1.0 } else { -1.0 };
            y_in[c] += (fw.dinv[c] - sg * reg) * v[c];
            for q in cp[c] as usize..cp[c + 1] as usize {
                let r = ci[q] as usize;
                y_in[r] += fw.lx[q] * v[c];
                y_in[c] += fw.lx[q] * v[r];
            }
        }
        let k = Kkt::of(&st, [fw.lx, fw.dinv, fw.w, fw.eta], &iw, li);
        let mut y = std::vec![0.0; dim];
        kkt_mul(&k, &v, &mut y);
        let scale = 1.0 + y.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for r in 0..dim {
            let o = iw.perm[r] as usize;
            let dense: f64 = (0..dim).map(|c| kd[o][c] * v[iw.iperm[c] as usize]).sum();
            assert!(
                (y[r] - dense).abs() <= 1e-12 * scale,
                "identity {identity}, row {o}: product {} against dense {dense}",
                y[r]
            );
            assert!(
                (y_in[r] - dense).abs() <= 1e-12 * scale,
                "identity {identity}, row {o}: in-place values {} against dense {dense}",
                y_in[r]
            );
        }
    }
}
