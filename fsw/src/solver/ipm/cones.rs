//! Cone operations for the interior-point method: Nesterov–Todd scaling, Jordan products,
//! step-to-boundary and interior shifts for `{0}`, `ℝ₊` and second-order cones.
//!
//! A cone is described by a [`ConeSpan`] (kind, first row, dimension); all vectors are the
//! full `m`-length slack/dual vectors and each function touches only the cone's rows.
//!
//! Notation (second-order cone of dimension q, `u = (u₀, u₁)`):
//! - Jordan product `u ∘ v = (uᵀv, u₀v₁ + v₀u₁)`, identity `e = (1, 0)`.
//! - NT scaling `W = η [w₀ w₁ᵀ; w₁ I + w₁w₁ᵀ/(1 + w₀)]`, symmetric, `W z = W⁻¹ s = λ`,
//!   `WᵀW = η²(2wwᵀ − J)` with `J = diag(1, −1, …, −1)`.

#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

use libm::sqrt;

/// Kind of a cone block inside the solver's cone table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Equality rows (`s = 0`, `z` free).
    Zero,
    /// Nonnegative orthant rows.
    Nonneg,
    /// One second-order cone.
    Soc,
}

/// One cone: kind, first row and dimension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ConeSpan {
    pub kind: Kind,
    pub start: usize,
    pub dim: usize,
}

impl ConeSpan {
    /// The cone's row range.
    pub fn rows(&self) -> core::ops::Range<usize> {
        self.start..self.start + self.dim
    }

    /// Entries of this cone's block in the upper triangle of `WᵀW`.
    pub const fn h_entries(&self) -> usize {
        match self.kind {
            Kind::Zero | Kind::Nonneg => self.dim,
            Kind::Soc => self.dim * (self.dim + 1) / 2,
        }
    }

    /// Barrier degree.
    pub const fn degree(&self) -> usize {
        match self.kind {
            Kind::Zero => 0,
            Kind::Nonneg => self.dim,
            Kind::Soc => 1,
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `u₀² − ‖u₁‖²` (the "J-norm" squared) of a second-order cone vector.
fn soc_residual(u: &[f64]) -> f64 {
    match u.split_first() {
        Some((u0, u1)) => u0 * u0 - dot(u1, u1),
        None => 0.0,
    }
}

/// Updates the NT scaling of one cone from interior `s`, `z`.
///
/// Writes `w` (rows of the cone; for `ℝ₊` `wᵢ = √(sᵢ/zᵢ)`, for SOC the unit vector `w̄`),
/// `λ = W z` and returns `η` (1 for `ℝ₊`). Returns `None` if `s` or `z` is not interior.
pub(crate) fn update_scaling(
    c: &ConeSpan,
    s: &[f64],
    z: &[f64],
    w: &mut [f64],
    lambda: &mut [f64],
) -> Option<f64> {
    let r = c.rows();
    let (s, z, w, lambda) = (
        &s[r.clone()],
        &z[r.clone()],
        &mut w[r.clone()],
        &mut lambda[r],
    );
    match c.kind {
        Kind::Zero => {
            w.fill(0.0);
            lambda.fill(0.0);
            Some(1.0)
        }
        Kind::Nonneg => {
            for i in 0..s.len() {
                if !(s[i] > 0.0 && z[i] > 0.0) {
                    return None;
                }
                w[i] = sqrt(s[i] / z[i]);
                lambda[i] = sqrt(s[i] * z[i]);
            }
            Some(1.0)
        }
        Kind::Soc => {
            let (sr, zr) = (soc_residual(s), soc_residual(z));
            if !(sr > 0.0 && zr > 0.0 && s[0] > 0.0 && z[0] > 0.0) {
                return None;
            }
            let (ss, zs) = (sqrt(sr), sqrt(zr));
            let mut sz = 0.0;
            for i in 0..s.len() {
                sz += (s[i] / ss) * (z[i] / zs);
            }
            let gamma = sqrt(0.5 * (1.0 + sz));
            if !(gamma > 0.0) {
                return None;
            }
            w[0] = (s[0] / ss + z[0] / zs) / (2.0 * gamma);
            for i in 1..s.len() {
                w[i] = (s[i] / ss - z[i] / zs) / (2.0 * gamma);
            }
            // Re-normalise so that w₀ = √(1 + ‖w₁‖²) holds to rounding.
            let w1sq = dot(&w[1..], &w[1..]);
            w[0] = sqrt(1.0 + w1sq);
            let eta = sqrt(ss / zs);
            soc_w_mul(w, eta, z, lambda, false);
            Some(eta)
        }
    }
}

/// `out = W v` (or `W⁻¹ v` when `inverse`) for one second-order cone (local slices).
fn soc_w_mul(w: &[f64], eta: f64, v: &[f64], out: &mut [f64], inverse: bool) {
    let w0 = w[0];
    let w1v1 = dot(&w[1..], &v[1..]);
    let v0 = v[0];
    if inverse {
        let c = -v0 + w1v1 / (1.0 + w0);
        out[0] = (w0 * v0 - w1v1) / eta;
        for i in 1..v.len() {
            out[i] = (v[i] + c * w[i]) / eta;
        }
    } else {
        let c = v0 + w1v1 / (1.0 + w0);
        out[0] = eta * (w0 * v0 + w1v1);
        for i in 1..v.len() {
            out[i] = eta * (v[i] + c * w[i]);
        }
    }
}

/// `out = W v` or `W⁻¹ v` on one cone's rows (zero cone: `out = 0`).
pub(crate) fn w_mul(c: &ConeSpan, w: &[f64], eta: f64, v: &[f64], out: &mut [f64], inverse: bool) {
    let r = c.rows();
    let (w, v, out) = (&w[r.clone()], &v[r.clone()], &mut out[r]);
    match c.kind {
        Kind::Zero => out.fill(0.0),
        Kind::Nonneg => {
            for i in 0..v.len() {
                out[i] = if inverse { v[i] / w[i] } else { v[i] * w[i] };
            }
        }
        Kind::Soc => soc_w_mul(w, eta, v, out, inverse),
    }
}

/// `out = WᵀW v` on one cone's rows (zero cone: `out = 0`).
pub(crate) fn h_mul(c: &ConeSpan, w: &[f64], eta: f64, v: &[f64], out: &mut [f64]) {
    let r = c.rows();
    let (w, v, out) = (&w[r.clone()], &v[r.clone()], &mut out[r]);
    match c.kind {
        Kind::Zero => out.fill(0.0),
        Kind::Nonneg => {
            for i in 0..v.len() {
                out[i] = w[i] * w[i] * v[i];
            }
        }
        Kind::Soc => {
            // η²(2 w (wᵀv) − J v)
            let e2 = eta * eta;
            let wv = dot(w, v);
            out[0] = e2 * (2.0 * w[0] * wv - v[0]);
            for i in 1..v.len() {
                out[i] = e2 * (2.0 * w[i] * wv + v[i]);
            }
        }
    }
}

/// Emits the upper triangle of `−WᵀW` of one cone, column by column (row ≤ col), as
/// `put(index, is_diagonal, value)` with `index < ConeSpan::h_entries()`.
pub(crate) fn write_neg_h(
    c: &ConeSpan,
    w: &[f64],
    eta: f64,
    put: &mut impl FnMut(usize, bool, f64),
) {
    let w = &w[c.rows()];
    match c.kind {
        Kind::Zero => (0..w.len()).for_each(|i| put(i, true, 0.0)),
        Kind::Nonneg => {
            for (i, wi) in w.iter().enumerate() {
                put(i, true, -(wi * wi));
            }
        }
        Kind::Soc => {
            let e2 = eta * eta;
            let mut k = 0;
            for col in 0..w.len() {
                for row in 0..=col {
                    put(k, row == col, soc_neg_h_entry(w, e2, row, col));
                    k += 1;
                }
            }
        }
    }
}

/// Entry `(row, col)` of a second-order cone's `−WᵀW = −η²(2wwᵀ − J)` (`e2 = η²`, `w` the
/// cone's scaling point), formed the one way both the KKT values ([`write_neg_h`]) and the
/// refinement's product with them use: the product must round as the factor's copy does
/// (the rank-one form `−η²(2w(wᵀv) + Jv)` does not, and costs late iterations of
/// ill-conditioned cones; docs/solver.md, "Workspace", part 12).
#[inline(always)]
pub(crate) fn soc_neg_h_entry(w: &[f64], e2: f64, row: usize, col: usize) -> f64 {
    let jd = if row != col {
        0.0
    } else if row == 0 {
        -1.0
    } else {
        1.0
    };
    -e2 * (2.0 * w[row] * w[col] + jd)
}

/// Emits the upper triangle of `−I` (identity scaling; zero cone: 0) like [`write_neg_h`].
pub(crate) fn write_neg_identity(c: &ConeSpan, put: &mut impl FnMut(usize, bool, f64)) {
    match c.kind {
        Kind::Zero => (0..c.dim).for_each(|i| put(i, true, 0.0)),
        Kind::Nonneg => (0..c.dim).for_each(|i| put(i, true, -1.0)),
        Kind::Soc => {
            let mut k = 0;
            for col in 0..c.dim {
                for row in 0..=col {
                    put(k, row == col, if row == col { -1.0 } else { 0.0 });
                    k += 1;
                }
            }
        }
    }
}

/// `out = u ∘ v` on one cone's rows.
pub(crate) fn circ(c: &ConeSpan, u: &[f64], v: &[f64], out: &mut [f64]) {
    let r = c.rows();
    let (u, v, out) = (&u[r.clone()], &v[r.clone()], &mut out[r]);
    match c.kind {
        Kind::Zero => out.fill(0.0),
        Kind::Nonneg => {
            for i in 0..u.len() {
                out[i] = u[i] * v[i];
            }
        }
        Kind::Soc => {
            out[0] = dot(u, v);
            for i in 1..u.len() {
                out[i] = u[0] * v[i] + v[0] * u[i];
            }
        }
    }
}

/// `out = λ \ v` (solves `λ ∘ out = v`) on one cone's rows.
pub(crate) fn inv_circ(c: &ConeSpan, lambda: &[f64], v: &[f64], out: &mut [f64]) {
    let r = c.rows();
    let (l, v, out) = (&lambda[r.clone()], &v[r.clone()], &mut out[r]);
    match c.kind {
        Kind::Zero => out.fill(0.0),
        Kind::Nonneg => {
            for i in 0..l.len() {
                out[i] = v[i] / l[i];
            }
        }
        Kind::Soc => {
            let rho = soc_residual(l);
            let x0 = (l[0] * v[0] - dot(&l[1..], &v[1..])) / rho;
            out[0] = x0;
            for i in 1..l.len() {
                out[i] = (v[i] - x0 * l[i]) / l[0];
            }
        }
    }
}

/// Adds `a · e` to one cone's rows (`e` the cone's identity).
pub(crate) fn add_identity(c: &ConeSpan, a: f64, v: &mut [f64]) {
    let v = &mut v[c.rows()];
    match c.kind {
        Kind::Zero => {}
        Kind::Nonneg => v.iter_mut().for_each(|x| *x += a),
        Kind::Soc => v[0] += a,
    }
}

/// Largest `α ≤ alpha_max` with `u + α d` in the cone (zero cone: `alpha_max`).
pub(crate) fn step_length(c: &ConeSpan, u: &[f64], d: &[f64], alpha_max: f64) -> f64 {
    let r = c.rows();
    let (u, d) = (&u[r.clone()], &d[r]);
    let mut alpha = alpha_max;
    match c.kind {
        Kind::Zero => {}
        Kind::Nonneg => {
            // Only the rows that leave the orthant within the current α shorten it; the
            // test is a multiply-add, the division is taken on those rows only (few, and α
            // only falls, so the branch is predictable).
            for (&ui, &di) in u.iter().zip(d) {
                if ui + alpha * di < 0.0 {
                    alpha = alpha.min(-ui / di);
                }
            }
        }
        Kind::Soc => {
            // The steps that stay in the cone form an interval [0, α*] (`u` is interior and
            // the cone convex), so a cone that holds `u + α d` does not shorten the step: one
            // pass, no square root or division. Most cones of a guidance SOCP do not block.
            if let (Some((&u0, u1)), Some((&d0, d1))) = (u.split_first(), d.split_first()) {
                let w0 = u0 + alpha * d0;
                let mut w1 = 0.0;
                for (&ui, &di) in u1.iter().zip(d1) {
                    let wi = ui + alpha * di;
                    w1 += wi * wi;
                }
                if w0 >= 0.0 && w0 * w0 - w1 >= 0.0 {
                    return alpha.max(0.0);
                }
            }
            // f(α) = a α² + b α + c ≥ 0 with c > 0; also keep u₀ + α d₀ ≥ 0.
            let a = soc_residual(d);
            let b = 2.0 * (u[0] * d[0] - dot(&u[1..], &d[1..]));
            let cc = soc_residual(u).max(0.0);
            let disc = b * b - 4.0 * a * cc;
            let mut root = f64::INFINITY;
            if disc >= 0.0 {
                let sq = sqrt(disc);
                let q = -0.5 * (b + if b >= 0.0 { sq } else { -sq });
                for r in [
                    if a != 0.0 { q / a } else { f64::INFINITY },
                    if q != 0.0 { cc / q } else { f64::INFINITY },
                ] {
                    if r > 0.0 && r < root {
                        root = r;
                    }
                }
                if a == 0.0 && b < 0.0 {
                    root = root.min(-cc / b);
                }
            }
            if d[0] < 0.0 {
                root = root.min(-u[0] / d[0]);
            }
            alpha = alpha.min(root);
        }
    }
    alpha.max(0.0)
}

/// Margins of one cone's rows for the initial shift into the interior (Clarabel's symmetric
/// initialisation): `(min_margin, pos_margin)`, i.e. the smallest eigenvalue-like margin
/// (`min vᵢ` for `ℝ₊`, `v₀ − ‖v₁‖` for SOC; +∞ for the zero cone) and the sum of the
/// positive parts.
pub(crate) fn margins(c: &ConeSpan, v: &[f64]) -> (f64, f64) {
    let v = &v[c.rows()];
    match c.kind {
        Kind::Zero => (f64::INFINITY, 0.0),
        Kind::Nonneg => {
            let min = v.iter().copied().fold(f64::INFINITY, f64::min);
            let pos = v.iter().map(|x| x.max(0.0)).sum();
            (min, pos)
        }
        Kind::Soc => {
            let a = v[0] - sqrt(dot(&v[1..], &v[1..]));
            (a, a.max(0.0))
        }
    }
}

/// Moves a warm-start pair `(s, z)` of one cone into the interior: each pair's smaller
/// member is raised until their product is at least `mu` (orthant rows entrywise; a
/// second-order cone through its margins `u₀ − ‖u₁‖`, shifted along the identity). Members
/// already large enough are kept, so a well-centred hint is unchanged. Zero-cone rows get
/// `s = 0` and keep their `z`.
pub(crate) fn warm_interior(c: &ConeSpan, s: &mut [f64], z: &mut [f64], mu: f64) {
    // The pair (a, b) of margins raised to a product of at least `mu`, neither below √mu
    // when both start at zero; negative margins (outside the cone) count as zero.
    let root = sqrt(mu);
    let fix = |a: f64, b: f64| {
        let (a, b) = (a.max(0.0), b.max(0.0));
        let a2 = a.max(mu / b.max(root));
        (a2, b.max(mu / a2.max(root)))
    };
    match c.kind {
        Kind::Zero => s[c.rows()].fill(0.0),
        Kind::Nonneg => {
            for (si, zi) in s[c.rows()].iter_mut().zip(z[c.rows()].iter_mut()) {
                (*si, *zi) = fix(*si, *zi);
            }
        }
        Kind::Soc => {
            let (ms, mz) = (margins(c, s).0, margins(c, z).0);
            let (a, b) = fix(ms, mz);
            s[c.start] += a - ms;
            z[c.start] += b - mz;
        }
    }
}

/// Sets the zero-cone rows of `v` to exactly zero.
pub(crate) fn zero_if_zero_cone(c: &ConeSpan, v: &mut [f64]) {
    if c.kind == Kind::Zero {
        v[c.rows()].fill(0.0);
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    /// `warm_interior` on random pairs, inside and outside their cones: afterwards both
    /// members are interior with a margin product of at least `mu`, only the first entry of
    /// a second-order cone moves, and a pair that met this already is left as it was.
    #[test]
    fn warm_interior_raises_each_pair_to_the_complementarity_floor() {
        let mut rnd = crate::solver::ipm::testgen::uniform(0x5eed_0024);
        let mu = 0.1;
        let (mut moved, mut kept) = (0, 0);
        for case in 0..3000 {
            let kind = [Kind::Soc, Kind::Nonneg, Kind::Zero][case % 3];
            let dim = 1 + (rnd() * 8.0) as usize + usize::from(kind == Kind::Soc);
            let c = ConeSpan {
                kind,
                start: 0,
                dim,
            };
            let scale = [1e-4, 0.3, 10.0][(case / 3) % 3];
            let mut draw = || -> std::vec::Vec<f64> {
                (0..dim).map(|_| scale * (2.0 * rnd() - 0.5)).collect()
            };
            let (s0, z0) = (draw(), draw());
            let (mut s, mut z) = (s0.clone(), z0.clone());
            warm_interior(&c, &mut s, &mut z, mu);
            let floor = mu * (1.0 - 1e-12);
            match kind {
                Kind::Zero => {
                    assert!(s.iter().all(|&v| v == 0.0));
                    assert_eq!(z, z0);
                }
                Kind::Nonneg => {
                    for i in 0..dim {
                        assert!(s[i] > 0.0 && z[i] > 0.0 && s[i] * z[i] >= floor);
                        if s0[i] > 0.0 && z0[i] > 0.0 && s0[i] * z0[i] >= mu {
                            assert_eq!((s[i], z[i]), (s0[i], z0[i]));
                            kept += 1;
                        } else {
                            moved += 1;
                        }
                    }
                }
                Kind::Soc => {
                    let (ms, mz) = (margins(&c, &s).0, margins(&c, &z).0);
                    assert!(ms > 0.0 && mz > 0.0 && ms * mz >= floor, "{ms} {mz}");
                    assert_eq!(s[1..], s0[1..]);
                    assert_eq!(z[1..], z0[1..]);
                    let (ms0, mz0) = (margins(&c, &s0).0, margins(&c, &z0).0);
                    if ms0 > 0.0 && mz0 > 0.0 && ms0 * mz0 >= mu {
                        assert_eq!((s[0], z[0]), (s0[0], z0[0]));
                        kept += 1;
                    } else {
                        moved += 1;
                    }
                }
            }
        }
        assert!(moved > 500 && kept > 100, "moved {moved}, kept {kept}");
    }

    #[test]
    fn nt_scaling_maps_z_to_lambda_and_s() {
        let c = ConeSpan {
            kind: Kind::Soc,
            start: 0,
            dim: 4,
        };
        let s = [3.0, 1.0, -0.5, 0.7];
        let z = [2.0, -0.3, 0.9, 0.1];
        let (mut w, mut lam) = ([0.0; 4], [0.0; 4]);
        let eta = update_scaling(&c, &s, &z, &mut w, &mut lam).unwrap();
        // W⁻¹ s = λ as well.
        let mut l2 = [0.0; 4];
        w_mul(&c, &w, eta, &s, &mut l2, true);
        for i in 0..4 {
            assert!((lam[i] - l2[i]).abs() < 1e-12, "{lam:?} {l2:?}");
        }
        // WᵀW z = s.
        let mut hz = [0.0; 4];
        h_mul(&c, &w, eta, &z, &mut hz);
        for i in 0..4 {
            assert!((hz[i] - s[i]).abs() < 1e-12);
        }
        // λ \ (λ ∘ v) = v.
        let v = [0.3, -1.0, 2.0, 0.5];
        let (mut p, mut back) = ([0.0; 4], [0.0; 4]);
        circ(&c, &lam, &v, &mut p);
        inv_circ(&c, &lam, &p, &mut back);
        for i in 0..4 {
            assert!((back[i] - v[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn soc_step_length_hits_boundary() {
        let c = ConeSpan {
            kind: Kind::Soc,
            start: 0,
            dim: 3,
        };
        let u = [1.0, 0.0, 0.0];
        let d = [0.0, 1.0, 0.0];
        let a = step_length(&c, &u, &d, 10.0);
        assert!((a - 1.0).abs() < 1e-12, "{a}");
        let d_in = [1.0, 0.5, 0.0];
        assert_eq!(step_length(&c, &u, &d_in, 10.0), 10.0);
        let d_out = [-1.0, 0.0, 0.0];
        assert!((step_length(&c, &u, &d_out, 10.0) - 1.0).abs() < 1e-12);
    }

    /// The largest `α ≤ α_max` with `u + α d` in the cone, by bisection on membership
    /// alone (independent of the closed forms under test).
    fn bisect_step(kind: Kind, u: &[f64], d: &[f64], alpha_max: f64) -> f64 {
        let inside = |a: f64| {
            let w: std::vec::Vec<f64> = u.iter().zip(d).map(|(x, y)| x + a * y).collect();
            match kind {
                Kind::Soc => w[0] >= 0.0 && w[0] * w[0] >= dot(&w[1..], &w[1..]),
                _ => w.iter().all(|&x| x >= 0.0),
            }
        };
        if inside(alpha_max) {
            return alpha_max;
        }
        let (mut lo, mut hi) = (0.0, alpha_max);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if inside(mid) { lo = mid } else { hi = mid }
        }
        lo
    }

    #[test]
    fn step_lengths_match_bisection_on_random_directions() {
        let mut rnd = crate::solver::ipm::testgen::uniform(0x5eed_0001);
        let (mut blocked, mut free) = (0, 0);
        for case in 0..2000 {
            let kind = if case % 2 == 0 {
                Kind::Soc
            } else {
                Kind::Nonneg
            };
            let dim = 2 + (rnd() * 10.0) as usize;
            // An interior point: u₀ above ‖u₁‖ by a random margin (SOC), positive entries.
            let mut u: std::vec::Vec<f64> = (0..dim).map(|_| 2.0 * rnd() - 1.0).collect();
            match kind {
                Kind::Soc => u[0] = libm::sqrt(dot(&u[1..], &u[1..])) + 1e-3 + rnd(),
                _ => u.iter_mut().for_each(|x| *x = x.abs() + 1e-3),
            }
            let scale = [0.1, 1.0, 10.0][case % 3];
            let d: std::vec::Vec<f64> = (0..dim).map(|_| scale * (2.0 * rnd() - 1.0)).collect();
            let alpha_max = [1.0, 0.3, 5.0][(case / 3) % 3];
            let c = ConeSpan {
                kind,
                start: 0,
                dim,
            };
            let a = step_length(&c, &u, &d, alpha_max);
            let want = bisect_step(kind, &u, &d, alpha_max);
            assert!(
                (a - want).abs() <= 1e-9 * want.max(1.0),
                "case {case}: {kind:?} step {a}, bisection {want}, u {u:?}, d {d:?}"
            );
            if want < alpha_max {
                blocked += 1
            } else {
                free += 1
            }
        }
        // Both branches (the early return and the boundary) are exercised.
        assert!(
            blocked > 300 && free > 300,
            "blocked {blocked}, free {free}"
        );
    }
}
