//! Numerical-sensitivity probe: a conic-solver wrapper that perturbs every SOCP's cost vector.
//!
//! [`PerturbedCost`] hands the wrapped solver the guidance SOCP with each cost coefficient
//! moved by `rel · ‖c‖∞ · u`, `u` uniform in [−1, 1] from a seeded ChaCha8 stream (one draw
//! per coefficient per solve, in order, so a flight stays deterministic for a given seed).
//! The feasible set is unchanged, so every SCvx decision keeps its meaning; only which
//! point of a nearly flat optimum the solver returns can change.
//!
//! What it is for: a perturbation of 1e-10 of ‖c‖∞ is far below what either conic solver
//! resolves at its 1e-8 stopping tolerances. How much such a change moves a flight's landing figures is the
//! flight's numerical noise floor: two solvers whose flights differ by less cannot be told
//! apart by that flight (`sil fly --cost-perturbation 1e-10 --perturbation-seed N`;
//! `tests/tests/flights.rs` and `docs/solver.md`, "Whole-flight checks").

use fsw::solver::{ConicProblem, ConicSolver, ProblemError, SolveInfo};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Largest relative cost perturbation accepted (beyond it the probe changes the problem, not
/// the numerics).
pub const MAX_REL: f64 = 1e-3;

/// A cost perturbation: relative size and seed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CostPerturbation {
    /// Size relative to ‖c‖∞ of each coefficient's shift, in (0, [`MAX_REL`]].
    pub rel: f64,
    /// Seed of the perturbation stream.
    pub seed: u64,
}

impl CostPerturbation {
    /// A validated perturbation; the error names the offending value.
    pub fn new(rel: f64, seed: u64) -> anyhow::Result<Self> {
        if !(rel.is_finite() && rel > 0.0 && rel <= MAX_REL) {
            anyhow::bail!("--cost-perturbation must be in (0, {MAX_REL}], got {rel}");
        }
        Ok(Self { rel, seed })
    }
}

/// `inner` solving every problem with its cost vector perturbed (see the module docs), or,
/// without a perturbation, exactly as `inner` alone.
#[derive(Debug)]
pub struct PerturbedCost<S> {
    inner: S,
    /// Relative size and stream; `None`: problems pass through unchanged.
    perturbation: Option<(f64, ChaCha8Rng)>,
    c: Vec<f64>,
}

impl<S> PerturbedCost<S> {
    /// Wraps `inner`.
    pub fn new(inner: S, p: Option<CostPerturbation>) -> Self {
        Self {
            inner,
            perturbation: p.map(|p| (p.rel, ChaCha8Rng::seed_from_u64(p.seed))),
            c: Vec::new(),
        }
    }
}

impl<S: ConicSolver> ConicSolver for PerturbedCost<S> {
    fn solve(
        &mut self,
        problem: &ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<SolveInfo, ProblemError> {
        let Some((rel, rng)) = &mut self.perturbation else {
            return self.inner.solve(problem, x, s, z);
        };
        let scale = *rel * problem.c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        self.c.clear();
        for &cj in problem.c {
            let u: f64 = rng.random_range(-1.0..=1.0);
            self.c.push(cj + scale * u);
        }
        let perturbed = ConicProblem {
            c: &self.c,
            ..*problem
        };
        self.inner.solve(&perturbed, x, s, z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fsw::solver::{ClarabelSolver, Cone, CscMatrix, SolveStatus};

    /// Records the cost vector it is given and solves with Clarabel.
    struct Spy {
        seen: Vec<Vec<f64>>,
        inner: ClarabelSolver,
    }

    impl ConicSolver for Spy {
        fn solve(
            &mut self,
            problem: &ConicProblem<'_>,
            x: &mut [f64],
            s: &mut [f64],
            z: &mut [f64],
        ) -> Result<SolveInfo, ProblemError> {
            self.seen.push(problem.c.to_vec());
            self.inner.solve(problem, x, s, z)
        }
    }

    /// min c'x over the box 0 ≤ x ≤ 1 (2 variables): x = (1, 0) for c = (−2, 1).
    fn solve_box(
        solver: &mut impl ConicSolver,
        c: &[f64],
    ) -> Result<(SolveInfo, Vec<f64>), ProblemError> {
        let (colptr, rowval, nzval) = ([0, 2, 4], [0, 2, 1, 3], [1.0, -1.0, 1.0, -1.0]);
        let a = CscMatrix {
            m: 4,
            n: 2,
            colptr: &colptr,
            rowval: &rowval,
            nzval: &nzval,
        };
        let (b, cones) = ([1.0, 1.0, 0.0, 0.0], [Cone::Nonnegative(4)]);
        let p = ConicProblem {
            p: None,
            c,
            a,
            b: &b,
            cones: &cones,
        };
        let (mut x, mut s, mut z) = (vec![0.0; 2], vec![0.0; 4], vec![0.0; 4]);
        let info = solver.solve(&p, &mut x, &mut s, &mut z)?;
        Ok((info, x))
    }

    fn spy() -> Spy {
        Spy {
            seen: Vec::new(),
            inner: ClarabelSolver::default(),
        }
    }

    #[test]
    fn shifts_stay_within_the_relative_bound_and_repeat_with_the_seed() {
        let c = [-2.0, 1.0];
        let run = |seed| {
            let p = CostPerturbation::new(1e-6, seed).unwrap();
            let mut w = PerturbedCost::new(spy(), Some(p));
            for _ in 0..3 {
                let (info, x) = solve_box(&mut w, &c).unwrap();
                assert_eq!(info.status, SolveStatus::Solved);
                assert!((x[0] - 1.0).abs() < 1e-6 && x[1].abs() < 1e-6, "{x:?}");
            }
            w.inner.seen
        };
        let (a, b, other) = (run(7), run(7), run(8));
        assert_eq!(a, b, "same seed, same perturbations");
        assert_ne!(a, other, "another seed, other perturbations");
        assert_ne!(a[0], a[1], "a fresh draw for every solve");
        for seen in &a {
            for (p, c0) in seen.iter().zip(&c) {
                let shift = (p - c0).abs();
                assert!(shift > 0.0 && shift <= 2e-6, "shift {shift}");
            }
        }
    }

    #[test]
    fn without_a_perturbation_problems_pass_through_unchanged() {
        let c = [-2.0, 1.0];
        let mut w = PerturbedCost::new(spy(), None);
        let (info, x) = solve_box(&mut w, &c).unwrap();
        assert_eq!(info.status, SolveStatus::Solved);
        assert!((x[0] - 1.0).abs() < 1e-6 && x[1].abs() < 1e-6, "{x:?}");
        assert_eq!(w.inner.seen, vec![c.to_vec()]);
    }

    #[test]
    fn out_of_range_sizes_are_refused() {
        for bad in [0.0, -1e-9, 2e-3, f64::NAN, f64::INFINITY] {
            let e = CostPerturbation::new(bad, 1).unwrap_err().to_string();
            assert!(e.contains("--cost-perturbation"), "{e}");
        }
        assert!(CostPerturbation::new(1e-10, 1).is_ok());
    }
}
