//! Seeded generators of test and benchmark SOCPs.
//!
//! - [`random_kkt`]: random feasible LPs, QPs and SOCPs whose optimum is known by
//!   construction: pick `x*`, then per cone a complementary pair `(s*, z*)` (`s* ∘ z* = 0`,
//!   strictly complementary), set `b = A x* + s*` and `c = −P x* − Aᵀ z*`. The KKT conditions
//!   then hold at `(x*, s*, z*)`, so the optimal value is `½x*ᵀPx* + cᵀx*`.
//! - [`infeasible`], [`unbounded`]: instances with a known certificate.
//! - [`powered_descent`]: a synthetic SCvx-like powered-descent subproblem with the sparsity of
//!   a discretised trajectory (K nodes, 7 states, 4 controls, FOH dynamics as banded dense
//!   blocks, L1 virtual control, SOC(4) thrust cones, SOC(3) glide-slope cones, thrust
//!   bounds and a tilt limit), used for the Clarabel-versus-embedded timing.
//! - [`dense_socp`]: second-order cones coupling every variable through dense blocks (wide
//!   supernodes), for the embedded solver's supernodal factor.

// Index loops follow the block structure of the matrices being written.
#![allow(clippy::needless_range_loop)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::cbf::OwnedProblem;
use fsw::solver::Cone;

/// A generated problem and what is known about its solution.
#[derive(Clone, Debug)]
pub struct Generated {
    /// The problem.
    pub problem: OwnedProblem,
    /// A primal optimum (feasible instances).
    pub x_opt: Vec<f64>,
    /// The optimal value (feasible instances).
    pub objective: f64,
    /// `true` when `P ≻ 0` or the construction makes `x*` the unique optimum.
    pub unique: bool,
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    // Sum of uniforms (Irwin–Hall, 12 terms): mean 0, variance 1; enough for test data.
    (0..12).map(|_| rng.random::<f64>()).sum::<f64>() - 6.0
}

/// A random feasible problem with a known optimum. `kind`: 0 = LP, 1 = SOCP, 2 = QP+SOC.
pub fn random_kkt(seed: u64, kind: u32) -> Generated {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = rng.random_range(3..=20usize);
    let ne = rng.random_range(0..=n / 3);
    // Enough active rows to pin x* down.
    let nl = rng.random_range(n..=2 * n + 4);
    let mut cones = Vec::new();
    if ne > 0 {
        cones.push(Cone::Zero(ne));
    }
    cones.push(Cone::Nonnegative(nl));
    if kind >= 1 {
        for _ in 0..rng.random_range(1..=4usize) {
            cones.push(Cone::SecondOrder(rng.random_range(2..=6usize)));
        }
    }
    let m: usize = cones.iter().map(|c| c.dim()).sum();
    // Sparse A with every column and row touched.
    let density = rng.random_range(0.2..0.6);
    let mut trip = Vec::new();
    for i in 0..m {
        let mut any = false;
        for j in 0..n {
            if rng.random::<f64>() < density {
                trip.push((i, j, normal(&mut rng)));
                any = true;
            }
        }
        if !any {
            trip.push((i, rng.random_range(0..n), normal(&mut rng)));
        }
    }
    for j in 0..n {
        trip.push((rng.random_range(0..m), j, normal(&mut rng)));
    }
    let x: Vec<f64> = (0..n).map(|_| normal(&mut rng)).collect();
    let mut s = vec![0.0; m];
    let mut z = vec![0.0; m];
    let mut row = 0;
    for c in &cones {
        match *c {
            Cone::Zero(d) => {
                for t in 0..d {
                    z[row + t] = normal(&mut rng);
                }
            }
            Cone::Nonnegative(d) => {
                for t in 0..d {
                    let v = 0.1 + rng.random::<f64>();
                    if rng.random::<f64>() < 0.6 {
                        z[row + t] = v;
                    } else {
                        s[row + t] = v;
                    }
                }
            }
            Cone::SecondOrder(d) => {
                let mut u: Vec<f64> = (0..d - 1).map(|_| normal(&mut rng)).collect();
                let nu = u.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-3);
                u.iter_mut().for_each(|v| *v /= nu);
                let (a, bb) = (0.2 + rng.random::<f64>(), 0.2 + rng.random::<f64>());
                match rng.random_range(0..3) {
                    0 => {
                        // Both on the boundary, opposite rays.
                        s[row] = a;
                        z[row] = bb;
                        for t in 1..d {
                            s[row + t] = a * u[t - 1];
                            z[row + t] = -bb * u[t - 1];
                        }
                    }
                    1 => {
                        // s interior, z = 0.
                        s[row] = a + 0.5;
                        for t in 1..d {
                            s[row + t] = 0.5 * a * u[t - 1];
                        }
                    }
                    _ => {
                        // z interior, s = 0.
                        z[row] = bb + 0.5;
                        for t in 1..d {
                            z[row + t] = 0.5 * bb * u[t - 1];
                        }
                    }
                }
            }
        }
        row += c.dim();
    }
    let b0 = vec![0.0; m];
    let c0 = vec![0.0; n];
    let mut p = OwnedProblem::from_triplets(n, m, trip, c0, b0, cones);
    // P (upper triangle): diagonal plus a few couplings, positive definite.
    let mut px = vec![0.0; n];
    if kind == 2 {
        let mut cp = vec![0usize; n + 1];
        let mut rv = Vec::new();
        let mut nz = Vec::new();
        for j in 0..n {
            if j > 0 && rng.random::<f64>() < 0.5 {
                rv.push(j - 1);
                nz.push(0.3 * normal(&mut rng).clamp(-1.0, 1.0));
            }
            rv.push(j);
            nz.push(1.0 + rng.random::<f64>());
            cp[j + 1] = rv.len();
        }
        for j in 0..n {
            for k in cp[j]..cp[j + 1] {
                let i = rv[k];
                px[i] += nz[k] * x[j];
                if i != j {
                    px[j] += nz[k] * x[i];
                }
            }
        }
        p.p = Some((cp, rv, nz));
    }
    // b = A x + s, c = −P x − Aᵀ z.
    let mut b = s.clone();
    let mut c: Vec<f64> = px.iter().map(|v| -v).collect();
    for j in 0..n {
        for k in p.colptr[j]..p.colptr[j + 1] {
            let i = p.rowval[k];
            b[i] += p.nzval[k] * x[j];
            c[j] -= p.nzval[k] * z[i];
        }
    }
    p.b = b;
    p.c = c;
    let objective = 0.5 * x.iter().zip(&px).map(|(a, b)| a * b).sum::<f64>()
        + p.c.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>();
    Generated {
        problem: p,
        x_opt: x,
        objective,
        unique: kind == 2,
    }
}

/// A random problem made primal infeasible: two rows `aᵀx ≤ β` and `aᵀx ≥ β + 1` are added
/// (certificate `z = (1, 1)` on them).
pub fn infeasible(seed: u64) -> OwnedProblem {
    let g = random_kkt(seed, (seed % 2) as u32);
    let p = g.problem;
    let (n, m) = (p.n, p.m);
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let a: Vec<f64> = (0..n).map(|_| normal(&mut rng)).collect();
    let beta = normal(&mut rng);
    let mut trip = Vec::new();
    for j in 0..n {
        for k in p.colptr[j]..p.colptr[j + 1] {
            trip.push((p.rowval[k], j, p.nzval[k]));
        }
        trip.push((m, j, a[j]));
        trip.push((m + 1, j, -a[j]));
    }
    let mut b = p.b.clone();
    b.push(beta);
    b.push(-beta - 1.0);
    let mut cones = p.cones.clone();
    cones.push(Cone::Nonnegative(2));
    OwnedProblem::from_triplets(n, m + 2, trip, p.c.clone(), b, cones)
}

/// A random feasible problem made unbounded: a new variable `t ≥ 0` with cost −1 that no
/// other row involves.
pub fn unbounded(seed: u64) -> OwnedProblem {
    let g = random_kkt(seed, (seed % 2) as u32);
    let p = g.problem;
    let (n, m) = (p.n, p.m);
    let mut trip = Vec::new();
    for j in 0..n {
        for k in p.colptr[j]..p.colptr[j + 1] {
            trip.push((p.rowval[k], j, p.nzval[k]));
        }
    }
    trip.push((m, n, -1.0));
    let mut b = p.b.clone();
    b.push(0.0);
    let mut c = p.c.clone();
    c.push(-1.0);
    let mut cones = p.cones.clone();
    cones.push(Cone::Nonnegative(1));
    OwnedProblem::from_triplets(n + 1, m + 1, trip, c, b, cones)
}

/// Variables per node of [`powered_descent`]: state 7, control 4, virtual control 7, its L1
/// bound 7.
pub const PD_VARS_PER_NODE: usize = 25;

/// [`powered_descent`] with a quadratic control-effort term `½ w Σ‖u_k‖²` (`w = 1`) added,
/// which makes the optimum unique (for solution comparisons) and exercises `P`.
pub fn powered_descent_qp(k: usize, seed: u64) -> OwnedProblem {
    let mut p = powered_descent(k, seed);
    let w = 1.0;
    let n = p.n;
    let mut cp = vec![0usize; n + 1];
    let mut rv = Vec::new();
    let mut nz = Vec::new();
    for j in 0..n {
        if (7..11).contains(&(j % PD_VARS_PER_NODE)) {
            rv.push(j);
            nz.push(w);
        }
        cp[j + 1] = rv.len();
    }
    p.p = Some((cp, rv, nz));
    p
}

/// A synthetic SCvx-like powered-descent SOCP with `k` nodes (nondimensional units).
///
/// Per node: state `x = (r, v, m)` (7), control `u = (T, Γ)` (4), virtual control `ν` (7)
/// with `|ν| ≤ μ` (14 inequalities) and cost `w_ν Σ μ`. Rows: initial state (7) and final
/// position/velocity (6) equalities, FOH dynamics `x_{k+1} = A_k x_k + B⁻_k u_k + B⁺_k u_{k+1}
/// + d_k + ν_k` with dense 7×7 and 7×4 blocks (a double integrator with mass depletion, plus
/// seeded perturbations as a linearisation would give), `‖T_k‖ ≤ Γ_k` (SOC(4)),
/// glide slope `‖(r_y, r_z)‖ ≤ r_x tan γ` (SOC(3), all nodes but the last), `Γ_min ≤ Γ ≤ Γ_max`, tilt
/// `T_x ≥ Γ cos θ`. Objective: fuel `Σ Γ_k Δt` plus the virtual-control penalty.
pub fn powered_descent(k: usize, seed: u64) -> OwnedProblem {
    powered_descent_impl(k, seed, true)
}

/// [`powered_descent`] without the virtual control (11 variables per node: the lead's
/// "state 7, control 4" family; dynamics must then hold exactly).
pub fn powered_descent_lean(k: usize, seed: u64) -> OwnedProblem {
    powered_descent_impl(k, seed, false)
}

fn powered_descent_impl(k: usize, seed: u64, virtual_control: bool) -> OwnedProblem {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let k = k.max(2);
    let nv = if virtual_control {
        PD_VARS_PER_NODE
    } else {
        11
    };
    let n = nv * k;
    let xi = |node: usize, i: usize| node * nv + i; // state
    let ui = |node: usize, i: usize| node * nv + 7 + i; // control
    let vi = |node: usize, i: usize| node * nv + 11 + i; // virtual control
    let mi = |node: usize, i: usize| node * nv + 18 + i; // L1 bound
    let tf = 3.0;
    let dt = tf / (k - 1) as f64;
    let (g0, alpha_m) = (1.0, 0.05);
    let (gam_min, gam_max) = (0.3, 3.0);
    let tan_gs = (70.0f64).to_radians().tan();
    let cos_tilt = (30.0f64).to_radians().cos();
    let w_nu = 1e3;
    let mut trip: Vec<(usize, usize, f64)> = Vec::new();
    let mut b: Vec<f64> = Vec::new();
    let mut cones: Vec<Cone> = Vec::new();
    let mut row = 0usize;
    // Equalities: initial state, final position and velocity, dynamics.
    let x0 = [
        1.0 + 0.1 * rng.random::<f64>(),
        0.3 * normal(&mut rng),
        0.3 * normal(&mut rng),
        -0.5 + 0.1 * normal(&mut rng),
        0.1 * normal(&mut rng),
        0.1 * normal(&mut rng),
        1.0,
    ];
    for (i, &v) in x0.iter().enumerate() {
        trip.push((row, xi(0, i), 1.0));
        b.push(v);
        row += 1;
    }
    for i in 0..6 {
        trip.push((row, xi(k - 1, i), 1.0));
        b.push(0.0);
        row += 1;
    }
    for node in 0..k - 1 {
        // Nominal linearisation: r' = v, v' = T/m̄ − g e_x, m' = −α Γ.
        let mbar = 1.0 - 0.1 * node as f64 / k as f64;
        let mut a = [[0.0f64; 7]; 7];
        let mut bm = [[0.0f64; 4]; 7];
        let mut bp = [[0.0f64; 4]; 7];
        for i in 0..7 {
            a[i][i] = 1.0;
        }
        for i in 0..3 {
            a[i][3 + i] = dt;
            bm[i][i] = dt * dt / (6.0 * mbar);
            bp[i][i] = dt * dt / (3.0 * mbar);
            bm[3 + i][i] = 0.5 * dt / mbar;
            bp[3 + i][i] = 0.5 * dt / mbar;
        }
        bm[6][3] = -0.5 * alpha_m * dt;
        bp[6][3] = -0.5 * alpha_m * dt;
        // Perturbations (dense blocks, as the Jacobians of drag and attitude would be).
        for i in 0..7 {
            for j in 0..7 {
                a[i][j] += 1e-3 * dt * normal(&mut rng);
            }
            for j in 0..4 {
                bm[i][j] += 1e-3 * dt * normal(&mut rng);
                bp[i][j] += 1e-3 * dt * normal(&mut rng);
            }
        }
        // Gravity enters the affine term.
        let mut d = [0.0f64; 7];
        d[0] = -0.5 * g0 * dt * dt;
        d[3] = -g0 * dt;
        for i in 0..7 {
            // A x_k + B⁻u_k + B⁺u_{k+1} + ν_k − x_{k+1} = −d  →  s = 0 row.
            for j in 0..7 {
                trip.push((row, xi(node, j), a[i][j]));
            }
            for j in 0..4 {
                trip.push((row, ui(node, j), bm[i][j]));
                trip.push((row, ui(node + 1, j), bp[i][j]));
            }
            if virtual_control {
                trip.push((row, vi(node, i), 1.0));
            }
            trip.push((row, xi(node + 1, i), -1.0));
            b.push(-d[i]);
            row += 1;
        }
    }
    // The last node's virtual control is fixed to zero.
    for i in 0..7 {
        if !virtual_control {
            break;
        }
        trip.push((row, vi(k - 1, i), 1.0));
        b.push(0.0);
        row += 1;
    }
    cones.push(Cone::Zero(row));
    // Inequalities per node: |ν| ≤ μ (14), Γ bounds (2), tilt (1).
    let ineq_start = row;
    for node in 0..k {
        for i in 0..7 {
            if !virtual_control {
                break;
            }
            // ν − μ ≤ 0 and −ν − μ ≤ 0.
            trip.push((row, vi(node, i), 1.0));
            trip.push((row, mi(node, i), -1.0));
            b.push(0.0);
            row += 1;
            trip.push((row, vi(node, i), -1.0));
            trip.push((row, mi(node, i), -1.0));
            b.push(0.0);
            row += 1;
        }
        trip.push((row, ui(node, 3), -1.0));
        b.push(-gam_min);
        row += 1;
        trip.push((row, ui(node, 3), 1.0));
        b.push(gam_max);
        row += 1;
        // Γ cos θ − T_x ≤ 0.
        trip.push((row, ui(node, 3), cos_tilt));
        trip.push((row, ui(node, 0), -1.0));
        b.push(0.0);
        row += 1;
    }
    cones.push(Cone::Nonnegative(row - ineq_start));
    // Cones per node: thrust SOC(4) s = (Γ, T), glide slope SOC(3) s = (tan γ r_x, r_y, r_z).
    for node in 0..k {
        trip.push((row, ui(node, 3), -1.0));
        for i in 0..3 {
            trip.push((row + 1 + i, ui(node, i), -1.0));
        }
        b.extend([0.0; 4]);
        row += 4;
        cones.push(Cone::SecondOrder(4));
        if node == k - 1 {
            // The landing point is the cone's apex; leave it out (r = 0 there anyway).
            continue;
        }
        trip.push((row, xi(node, 0), -tan_gs));
        trip.push((row + 1, xi(node, 1), -1.0));
        trip.push((row + 2, xi(node, 2), -1.0));
        b.extend([0.0; 3]);
        row += 3;
        cones.push(Cone::SecondOrder(3));
    }
    let mut c = vec![0.0; n];
    for node in 0..k {
        c[ui(node, 3)] = dt;
        for i in 0..7 {
            if virtual_control {
                c[mi(node, i)] = w_nu;
            }
        }
    }
    OwnedProblem::from_triplets(n, row, trip, c, b, cones)
}

/// A seeded SOCP with dense blocks: `min Σ t_c + cᵀx` over `x ∈ [−1, 1]ⁿ` and
/// `‖A_c x − b_c‖ ≤ t_c` for `cones` second-order cones of dimension `q` whose `A_c` are
/// 60 % dense. Every cone couples all of `x`, so the KKT factor has wide dense supernodes
/// (the case the supernodal factor is for; the guidance SOCPs are not like this). Bounded
/// and feasible (`x = 0`, `t_c = ‖b_c‖`).
pub fn dense_socp(seed: u64, n: usize, cones: usize, q: usize) -> OwnedProblem {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xde75e);
    let nv = n + cones;
    let (mut trip, mut b, mut cl) = (Vec::new(), Vec::new(), Vec::new());
    let mut r = 0usize;
    for c in 0..cones {
        cl.push(Cone::SecondOrder(q));
        // s = b − A x: the first row is t_c, the others b_c − A_c x.
        trip.push((r, n + c, -1.0));
        b.push(0.0);
        r += 1;
        for _ in 1..q {
            for j in 0..n {
                if rng.random::<f64>() < 0.6 {
                    trip.push((r, j, rng.random_range(-1.0..1.0)));
                }
            }
            b.push(rng.random_range(-1.0..1.0));
            r += 1;
        }
    }
    cl.push(Cone::Nonnegative(2 * n));
    for j in 0..n {
        trip.push((r, j, 1.0));
        trip.push((r + 1, j, -1.0));
        b.extend([1.0, 1.0]);
        r += 2;
    }
    let c: Vec<f64> = (0..nv)
        .map(|j| {
            if j < n {
                rng.random_range(-0.5..0.5)
            } else {
                1.0
            }
        })
        .collect();
    OwnedProblem::from_triplets(nv, r, trip, c, b, cl)
}
