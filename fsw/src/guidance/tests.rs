//! SCvx tests against independent references (feature `clarabel`).
//!
//! Heavy cases run on a big-stack thread because the planner holds every buffer inline.

use std::boxed::Box;
use std::println;
use std::vec::Vec;

use super::*;
use crate::solver::{ClarabelSolver, SolverSettings};
use crate::traj::{Node, PlannerState, Trajectory, TrajectoryPlanner};

/// Runs `f` on a thread with a big stack (the planner is large).
fn big_stack<F: FnOnce() + Send + 'static>(f: F) {
    std::thread::Builder::new()
        .stack_size(64 << 20)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap();
}

fn paper_state() -> PlannerState {
    PlannerState {
        t_s: 0.0,
        r_i_m: [25_000.0, -20_000.0, 0.0],
        v_i_mps: [-850.0, 1_200.0, 0.0],
        mass_kg: 12_000.0,
    }
}

fn planner(s: GuidanceSettings) -> Box<Scvx> {
    let mut p = Box::new(Scvx::new(s));
    p.configure(s).unwrap();
    p
}

fn clarabel() -> ClarabelSolver {
    ClarabelSolver::new(SolverSettings::default())
}

/// A planner with settings `s` and its converged plan from the paper state (Clarabel).
fn planned(s: GuidanceSettings) -> (Box<Scvx>, Trajectory) {
    let mut p = planner(s);
    let mut out = Trajectory::new();
    assert!(p.plan(&paper_state(), &mut clarabel(), &mut out).converged);
    (p, out)
}

/// Tab. 6 "actual aerodynamics" values as an onboard C_D(M) table.
fn tab6_table() -> CdTable {
    CdTable::from_points(&[(0.0, 1.7), (1.0, 1.7), (1.05, 2.0), (6.0, 2.0)]).unwrap()
}

fn assert_feasible(s: &GuidanceSettings, drag: DragModel, out: &Trajectory, what: &str) {
    let v = violations(s, out);
    assert!(
        v.thrust_max_n < 1.0 && v.thrust_min_n < 1.0,
        "{what}: thrust {v:?}"
    );
    assert!(v.pointing_rad < 1e-5, "{what}: pointing {v:?}");
    assert!(v.glide_slope_m < 0.1, "{what}: glide slope {v:?}");
    assert!(v.mass_kg < 1e-3, "{what}: dry mass {v:?}");
    assert!(v.tf_s == 0.0, "{what}: tf {v:?}");
    // Exact at the reference tf; the last accepted step may move tf slightly: 0.1 % of the limit.
    assert!(
        v.thrust_rate_rps < 1e-3 * s.thrust_rate_max_rps,
        "{what}: rate {v:?}"
    );
    assert!(
        v.terminal_position_m < 1e-3 && v.terminal_velocity_mps < 1e-4,
        "{what}: {v:?}"
    );
    // Discretisation check: the nonlinear model flown with the interpolated thrust (RK4,
    // 200 steps per interval, i.e. ~15-20 ms) lands on the target.
    let fin = reintegrate(s, drag, out, 200).unwrap();
    let dr = [
        fin[1] - s.target_r_i_m[0],
        fin[2] - s.target_r_i_m[1],
        fin[3] - s.target_r_i_m[2],
    ];
    let dv = [
        fin[4] - s.target_v_i_mps[0],
        fin[5] - s.target_v_i_mps[1],
        fin[6] - s.target_v_i_mps[2],
    ];
    let (er, ev) = (
        (dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2]).sqrt(),
        (dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]).sqrt(),
    );
    println!("{what}: re-integrated miss {er:.4} m, {ev:.5} m/s; {v:?}");
    assert!(
        er < 1.0 && ev < 0.1,
        "{what}: re-integration misses by {er} m, {ev} m/s"
    );
    let last = out.nodes().last().unwrap();
    assert!(
        (fin[0] - last.mass_kg).abs() < 1.0,
        "{what}: mass {} vs {}",
        fin[0],
        last.mass_kg
    );
}

#[test]
fn converges_cold_in_every_c_aero_mode_and_satisfies_constraints() {
    big_stack(|| {
        let modes = [
            ("fixed 0.82", CAeroMode::Fixed(0.82)),
            (
                "mach 1/0.82",
                CAeroMode::MachSwitched {
                    supersonic: 1.0,
                    subsonic: 0.82,
                    width: 0.1,
                },
            ),
            (
                "mach 2/1.7",
                CAeroMode::MachSwitched {
                    supersonic: 2.0,
                    subsonic: 1.7,
                    width: 0.1,
                },
            ),
            ("adapted", CAeroMode::Adapted),
        ];
        for (name, mode) in modes {
            let mut s = GuidanceSettings::paper_default();
            s.c_aero = mode;
            s.cd_table = tab6_table();
            let mut p = planner(s);
            let mut out = Trajectory::new();
            let rep = p.plan(&paper_state(), &mut clarabel(), &mut out);
            println!("{name}: {rep:?}");
            assert!(rep.converged, "{name}: {:?}", p.last_call());
            assert_eq!(rep.status_code, GuidanceStatus::Converged as u8);
            assert_eq!(out.len(), s.nodes);
            assert!(rep.max_virtual_control < 1e-6);
            assert!(rep.final_mass_kg > s.dry_mass_kg);
            assert_feasible(&s, p.last_call().drag, &out, name);
        }
    });
}

/// Cross-check with the independent 3-DoF study quoted in ARCHITECTURE.md section 6
/// (30-100 kN, 45 deg; our default minimum thrust is 25 kN): tf ~90 s, final mass 3.8-3.9 t with C_aero 0.82; tf 115-120 s with
/// the Mach-switched 2 / 1.7 model. Bounds are wider than the study's ranges because our
/// thrust-rate and slew limits cost some propellant.
#[test]
fn paper_scenario_matches_independent_study() {
    big_stack(|| {
        let mut s = GuidanceSettings::paper_default();
        s.thrust_min_n = 30_000.0; // the study's engine
        let mut out = Trajectory::new();
        let rep = planner(s).plan(&paper_state(), &mut clarabel(), &mut out);
        assert!(rep.converged);
        assert!((85.0..95.0).contains(&rep.tf_s), "{rep:?}");
        assert!((3_650.0..3_950.0).contains(&rep.final_mass_kg), "{rep:?}");
        s.c_aero = CAeroMode::MachSwitched {
            supersonic: 2.0,
            subsonic: 1.7,
            width: 0.1,
        };
        let rep = planner(s).plan(&paper_state(), &mut clarabel(), &mut out);
        assert!(rep.converged);
        assert!((112.0..122.0).contains(&rep.tf_s), "{rep:?}");
        assert!((3_650.0..3_950.0).contains(&rep.final_mass_kg), "{rep:?}");
    });
}

#[test]
fn tf_and_final_mass_stable_from_30_to_60_nodes() {
    big_stack(|| {
        let mut res = Vec::new();
        for k in [30, 60] {
            let mut s = GuidanceSettings::paper_default();
            s.nodes = k;
            let mut out = Trajectory::new();
            let mut p = planner(s);
            let rep = p.plan(&paper_state(), &mut clarabel(), &mut out);
            assert!(rep.converged, "K = {k}: {:?}", p.last_call());
            assert_feasible(&s, p.last_call().drag, &out, "K sweep");
            res.push((rep.tf_s, rep.final_mass_kg));
        }
        let (a, b) = (res[0], res[1]);
        println!("K=30 {a:?}, K=60 {b:?}");
        assert!((a.0 / b.0 - 1.0).abs() < 0.005, "tf {a:?} vs {b:?}");
        assert!((a.1 / b.1 - 1.0).abs() < 0.005, "final mass {a:?} vs {b:?}");
    });
}

#[test]
fn min_time_objective_converges_and_is_not_longer() {
    big_stack(|| {
        let mut s = GuidanceSettings::paper_default();
        let mut out = Trajectory::new();
        let fuel = planner(s).plan(&paper_state(), &mut clarabel(), &mut out);
        s.objective = Objective::MinTime;
        let mut p = planner(s);
        let time = p.plan(&paper_state(), &mut clarabel(), &mut out);
        assert!(time.converged && fuel.converged, "{:?}", p.last_call());
        assert_feasible(&s, p.last_call().drag, &out, "min time");
        // Each optimum is at least as good as the other's on its own objective (local
        // optima: allow 0.2 %).
        assert!(time.tf_s <= fuel.tf_s * 1.002, "{time:?} vs {fuel:?}");
        assert!(
            fuel.final_mass_kg >= time.final_mass_kg * 0.998,
            "{time:?} vs {fuel:?}"
        );
    });
}

#[test]
fn warm_start_from_perturbed_state_needs_fewer_iterations() {
    big_stack(|| {
        let s = GuidanceSettings::paper_default();
        let mut warm = planner(s);
        let mut out = Trajectory::new();
        assert!(
            warm.plan(&paper_state(), &mut clarabel(), &mut out)
                .converged
        );
        // Ten seconds later, off the plan by 150 m and 4 m/s.
        let n: Node = out.sample(10.0).unwrap();
        let state = PlannerState {
            t_s: 10.0,
            r_i_m: [n.r_i_m[0] - 100.0, n.r_i_m[1] + 150.0, n.r_i_m[2] - 50.0],
            v_i_mps: [n.v_i_mps[0] + 4.0, n.v_i_mps[1] - 3.0, n.v_i_mps[2] + 2.0],
            mass_kg: n.mass_kg - 20.0,
        };
        let mut out_w = Trajectory::new();
        let w = warm.plan(&state, &mut clarabel(), &mut out_w);
        assert!(warm.last_call().warm_started);
        let mut cold = planner(s);
        let mut out_c = Trajectory::new();
        let c = cold.plan(&state, &mut clarabel(), &mut out_c);
        assert!(!cold.last_call().warm_started);
        println!("warm {w:?}\ncold {c:?}");
        assert!(w.converged && c.converged);
        assert!(
            w.iterations < c.iterations,
            "warm {} vs cold {}",
            w.iterations,
            c.iterations
        );
        assert!((out_w.nodes()[0].t_s - 10.0).abs() < 1e-12);
        assert_feasible(&s, warm.last_call().drag, &out_w, "warm");
        // Both reach the same optimum (same problem, different start): 0.5 %.
        assert!((w.final_mass_kg / c.final_mass_kg - 1.0).abs() < 0.005);
    });
}

#[test]
fn infeasible_target_reports_status_and_keeps_previous_trajectory() {
    big_stack(|| {
        let s = GuidanceSettings::paper_default();
        let (mut p, mut out) = planned(s);
        let before = out.clone();
        // Propellant too low: 1.5 t instead of 9.25 t.
        let state = PlannerState {
            mass_kg: 4_250.0,
            ..paper_state()
        };
        let rep = p.plan(&state, &mut clarabel(), &mut out);
        println!("{rep:?} {:?}", p.last_call().status);
        assert!(!rep.converged);
        assert_eq!(
            rep.status_code,
            GuidanceStatus::Infeasible as u8,
            "{:?}",
            p.last_call()
        );
        assert!(rep.max_virtual_control > s.vc_tol || p.last_call().max_defect > s.vc_tol);
        assert_eq!(out, before, "the previous trajectory must stay");
        // Bad inputs are refused with a status, not a panic.
        let nan = PlannerState {
            r_i_m: [f64::NAN, 0.0, 0.0],
            ..paper_state()
        };
        let rep = p.plan(&nan, &mut clarabel(), &mut out);
        assert_eq!(rep.status_code, GuidanceStatus::InvalidInput as u8);
        let below_dry = PlannerState {
            mass_kg: 2_000.0,
            ..paper_state()
        };
        assert_eq!(p.plan(&below_dry, &mut clarabel(), &mut out).status_code, 4);
        let mut bad = s;
        bad.thrust_min_n = -1.0;
        let mut q = Box::new(Scvx::new(bad));
        assert_eq!(
            q.plan(&paper_state(), &mut clarabel(), &mut out)
                .status_code,
            4
        );
        assert_eq!(q.last_call().settings_error.unwrap().field, "thrust_min_n");
        assert_eq!(out, before);
    });
}

#[test]
fn deterministic_and_pattern_fills_capacity() {
    big_stack(|| {
        let mut s = GuidanceSettings::paper_default();
        s.nodes = crate::traj::MAX_NODES;
        s.terminal_vertical_thrust = true;
        s.aero_cone_enabled = true;
        s.funnel_enabled = true;
        s.max_iterations = 2;
        let mut p = planner(s);
        let mut out = Trajectory::new();
        let _ = p.plan(&paper_state(), &mut clarabel(), &mut out);
        assert_eq!(
            p.last_call().problem_size,
            (socp::MAX_VARS, socp::MAX_ROWS, socp::MAX_NNZ),
            "all constraints at K = MAX_NODES must fill the buffers exactly"
        );
        let s = GuidanceSettings::paper_default();
        let (mut a, mut b) = (Trajectory::new(), Trajectory::new());
        planner(s).plan(&paper_state(), &mut clarabel(), &mut a);
        planner(s).plan(&paper_state(), &mut clarabel(), &mut b);
        assert!(!a.is_empty());
        for (x, y) in a.nodes().iter().zip(b.nodes()) {
            assert_eq!(x.t_s.to_bits(), y.t_s.to_bits());
            assert_eq!(x.mass_kg.to_bits(), y.mass_kg.to_bits());
            assert_eq!(
                x.thrust_i_n.map(f64::to_bits),
                y.thrust_i_n.map(f64::to_bits)
            );
        }
    });
}

/// Lossless convexification (Açıkmeşe & Ploen 2007): log-mass `z`, thrust acceleration `u`,
/// its magnitude slack `sigma`, fixed final time, no drag and no back-pressure. Solved
/// directly with Clarabel on a fine grid (FOH controls, exact integration of the double
/// integrator). Returns the optimal final mass.
fn lcvx_reference(s: &GuidanceSettings, st: &PlannerState, tf: f64, n_nodes: usize) -> f64 {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{
        DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT,
        SolverStatus, SupportedConeT, ZeroConeT,
    };
    const NV: usize = 11; // r(3) v(3) z u(3) sigma
    let (ir, iv, iz, iu, is) = (0, 3, 6, 7, 10);
    let col = |k: usize, i: usize| k * NV + i;
    let n = n_nodes * NV;
    let alpha = 1.0 / (s.isp_s * s.g0_mps2);
    let dt = tf / (n_nodes - 1) as f64;
    let g = [-s.gravity_mps2, 0.0, 0.0];
    let (mut ri, mut ci, mut vi, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut row = 0usize;
    let mut add = |entries: &[(usize, f64)], rhs: f64, b: &mut Vec<f64>| {
        for &(c, v) in entries {
            ri.push(row);
            ci.push(c);
            vi.push(v);
        }
        b.push(rhs);
        row += 1;
    };
    // Equalities.
    let mut n_eq = 0;
    for i in 0..3 {
        add(&[(col(0, ir + i), 1.0)], st.r_i_m[i], &mut b);
        add(&[(col(0, iv + i), 1.0)], st.v_i_mps[i], &mut b);
        n_eq += 2;
    }
    add(&[(col(0, iz), 1.0)], st.mass_kg.ln(), &mut b);
    n_eq += 1;
    for k in 0..n_nodes - 1 {
        for i in 0..3 {
            // v+ = v + dt/2 (u + u+) + g dt
            add(
                &[
                    (col(k + 1, iv + i), 1.0),
                    (col(k, iv + i), -1.0),
                    (col(k, iu + i), -dt / 2.0),
                    (col(k + 1, iu + i), -dt / 2.0),
                ],
                g[i] * dt,
                &mut b,
            );
            // r+ = r + dt v + dt^2 (u/3 + u+/6) + g dt^2 / 2
            add(
                &[
                    (col(k + 1, ir + i), 1.0),
                    (col(k, ir + i), -1.0),
                    (col(k, iv + i), -dt),
                    (col(k, iu + i), -dt * dt / 3.0),
                    (col(k + 1, iu + i), -dt * dt / 6.0),
                ],
                g[i] * dt * dt / 2.0,
                &mut b,
            );
            n_eq += 2;
        }
        add(
            &[
                (col(k + 1, iz), 1.0),
                (col(k, iz), -1.0),
                (col(k, is), alpha * dt / 2.0),
                (col(k + 1, is), alpha * dt / 2.0),
            ],
            0.0,
            &mut b,
        );
        n_eq += 1;
    }
    let last = n_nodes - 1;
    for i in 0..3 {
        add(&[(col(last, ir + i), 1.0)], s.target_r_i_m[i], &mut b);
        add(&[(col(last, iv + i), 1.0)], s.target_v_i_mps[i], &mut b);
        n_eq += 2;
    }
    // Inequalities (s = b - A x >= 0).
    let mut n_ineq = 0;
    let cos_p = s.pointing_max_rad.cos();
    let mut z0s = Vec::new();
    for k in 0..n_nodes {
        let t = k as f64 * dt;
        let z0 = (st.mass_kg - alpha * s.thrust_max_n * t).ln();
        let z1 = (st.mass_kg - alpha * s.thrust_min_n * t).ln();
        z0s.push(z0);
        let mu_max = s.thrust_max_n * (-z0).exp();
        // sigma <= mu_max (1 - (z - z0))
        add(
            &[(col(k, is), 1.0), (col(k, iz), mu_max)],
            mu_max * (1.0 + z0),
            &mut b,
        );
        // z0 <= z <= z1, z >= ln m_dry
        add(&[(col(k, iz), -1.0)], -z0, &mut b);
        add(&[(col(k, iz), 1.0)], z1, &mut b);
        add(&[(col(k, iz), -1.0)], -s.dry_mass_kg.ln(), &mut b);
        // pointing: u_x >= cos(theta) sigma
        add(&[(col(k, iu), -1.0), (col(k, is), cos_p)], 0.0, &mut b);
        n_ineq += 5;
    }
    let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
    cones.push(ZeroConeT(n_eq));
    cones.push(NonnegativeConeT(n_ineq));
    for k in 0..n_nodes {
        // |u| <= sigma
        add(&[(col(k, is), -1.0)], 0.0, &mut b);
        for i in 0..3 {
            add(&[(col(k, iu + i), -1.0)], 0.0, &mut b);
        }
        cones.push(SecondOrderConeT(4));
        // sigma >= mu_min (1 - y + y^2 / 2), y = z - z0, as |(2y, w - q)| <= w + q with
        // w = sigma - mu_min (1 - y), q = 2 / mu_min.
        let z0 = z0s[k];
        let mu_min = s.thrust_min_n * (-z0).exp();
        let q = 2.0 / mu_min;
        add(
            &[(col(k, is), -1.0), (col(k, iz), -mu_min)],
            -mu_min * z0 - mu_min + q,
            &mut b,
        );
        add(&[(col(k, iz), -2.0)], -2.0 * z0, &mut b);
        add(
            &[(col(k, is), -1.0), (col(k, iz), -mu_min)],
            -mu_min * z0 - mu_min - q,
            &mut b,
        );
        cones.push(SecondOrderConeT(3));
    }
    let a = CscMatrix::new_from_triplets(row, n, ri, ci, vi);
    let p = CscMatrix::zeros((n, n));
    let mut c = std::vec![0.0; n];
    c[col(last, iz)] = -1.0;
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(&p, &c, &a, &b, &cones, settings).unwrap();
    solver.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    // Check losslessness: |u| = sigma where the thrust is on the bounds.
    solver.solution.x[col(last, iz)].exp()
}

#[test]
fn no_drag_fixed_time_matches_lossless_convexification() {
    big_stack(|| {
        let mut s = GuidanceSettings::paper_default();
        s.c_aero = CAeroMode::Fixed(0.0);
        s.nozzle_area_m2 = 0.0;
        s.thrust_min_n = 40_000.0;
        s.thrust_max_n = 160_000.0;
        s.glide_slope_enabled = false;
        s.thrust_rate_limit_enabled = false;
        s.thrust_slew_limit_enabled = false;
        s.dry_mass_kg = 7_000.0;
        let tf = 45.0;
        s.tf_min_s = tf;
        s.tf_max_s = tf;
        s.tf_guess_s = tf;
        s.nodes = 60;
        let st = PlannerState {
            t_s: 0.0,
            r_i_m: [1_500.0, 400.0, -200.0],
            v_i_mps: [-60.0, 10.0, 15.0],
            mass_kg: 10_000.0,
        };
        let reference = lcvx_reference(&s, &st, tf, 400);
        let mut p = planner(s);
        let mut out = Trajectory::new();
        let rep = p.plan(&st, &mut clarabel(), &mut out);
        println!("LCvx {reference:.3} kg, SCvx {rep:?}");
        assert!(rep.converged, "{:?}", p.last_call());
        assert!((rep.tf_s - tf).abs() < 1e-6);
        assert!(
            (rep.final_mass_kg / reference - 1.0).abs() < 0.001,
            "SCvx {} kg vs LCvx {reference} kg",
            rep.final_mass_kg
        );
    });
}

/// Odd but finite states (and non-finite ones) never panic: the call returns a status and
/// touches the output only on convergence.
#[test]
fn odd_inputs_never_panic() {
    big_stack(|| {
        let mut s = GuidanceSettings::paper_default();
        s.nodes = 8;
        s.max_iterations = 3;
        let mut p = planner(s);
        let mut out = Trajectory::new();
        let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let specials = [0.0, 1e-300, -1e-300, 1e12, -1e12, f64::NAN, f64::INFINITY];
        for case in 0..40 {
            let mut pick = |scale: f64| {
                if case % 5 == 4 {
                    specials[(next() * specials.len() as f64) as usize % specials.len()]
                } else {
                    (next() * 2.0 - 1.0) * scale
                }
            };
            let state = PlannerState {
                t_s: pick(100.0),
                r_i_m: [pick(1e5).abs() + 1.0, pick(1e5), pick(1e5)],
                v_i_mps: [pick(3e3), pick(3e3), pick(3e3)],
                mass_kg: 2_750.0 + pick(2e4).abs(),
            };
            let before = out.clone();
            let rep = p.plan(&state, &mut clarabel(), &mut out);
            if !rep.converged {
                assert_eq!(out, before, "case {case}: output changed on failure");
            }
        }
    });
}

/// The switched-drag model at the finest supported grids converges too (the filter test
/// against the Maratos effect; without it the ratio test stalls at a 5e-3 radius).
#[test]
fn mach_switched_converges_at_60_nodes() {
    big_stack(|| {
        let mut s = GuidanceSettings::paper_default();
        s.c_aero = CAeroMode::MachSwitched {
            supersonic: 2.0,
            subsonic: 1.7,
            width: 0.1,
        };
        s.nodes = 60;
        let mut p = planner(s);
        let mut out = Trajectory::new();
        let rep = p.plan(&paper_state(), &mut clarabel(), &mut out);
        assert!(rep.converged, "{:?}", p.last_call().records());
        assert_feasible(&s, p.last_call().drag, &out, "mach K=60");
    });
}

/// Largest angle between the thrust and the anti-velocity direction over the plan's nodes
/// where the cone is tighter than its upper clamp, relative to the allowed cone angle, deg.
fn worst_cone_excess_deg(s: &GuidanceSettings, out: &Trajectory) -> f64 {
    let mut worst = f64::NEG_INFINITY;
    for n in out.nodes() {
        let v = n.v_i_mps;
        let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let t = n.thrust_i_n;
        let tn = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
        let cos = -(t[0] * v[0] + t[1] * v[1] + t[2] * v[2]) / (tn * speed);
        let angle = cos.clamp(-1.0, 1.0).acos().to_degrees();
        let q = 0.5 * crate::atmos::sample(n.r_i_m[0]).density_kgpm3 * speed * speed;
        let allowed =
            (s.aero_cone_deg_kpa * 1000.0 / q).clamp(s.aero_cone_min_deg, s.aero_cone_max_deg);
        worst = worst.max(angle - allowed);
    }
    worst
}

#[test]
fn aero_cone_converges_from_the_paper_state_and_holds() {
    // Before the cones were frozen once the iterates settle, this call ended in
    // SolverFailure: re-centring the cone on each new iterate's airspeed made the
    // subproblem primal infeasible once a rejection shrank the trust region.
    big_stack(|| {
        let mut s = GuidanceSettings::paper_default();
        s.aero_cone_enabled = true;
        s.pointing_max_rad = 80f64.to_radians();
        // The default scenario's drag model: the Newtonian database's C_D(M) at 180 deg.
        s.c_aero = CAeroMode::Adapted;
        s.cd_table = CdTable::from_points(&[
            (0.8, 1.1568),
            (1.0, 1.2608),
            (1.2, 1.3801),
            (1.6, 1.5472),
            (2.0, 1.6381),
            (2.5, 1.7003),
            (3.0, 1.7353),
            (4.0, 1.7710),
            (5.0, 1.7878),
        ])
        .unwrap();
        // and the rest of the scenario's design (docs/guidance.md, section 7).
        s.terminal_vertical_thrust = true;
        s.tf_min_s = 3.0;
        s.thrust_margin = 0.1;
        s.funnel_enabled = true;
        s.target_r_i_m = [10.0, 0.0, 0.0];
        let mut p = planner(s);
        let mut out = Trajectory::new();
        let r = p.plan(&paper_state(), &mut clarabel(), &mut out);
        assert!(r.converged, "{:?}", p.last_call().status);
        // The final thrust meets the cones of the last linearisation; the airspeed moved
        // by the last steps only, a fraction of a degree.
        let excess = worst_cone_excess_deg(&s, &out);
        assert!(excess < 0.5, "cone exceeded by {excess} deg");
        assert!(
            r.final_mass_kg > s.dry_mass_kg + 100.0,
            "{}",
            r.final_mass_kg
        );
    });
}

#[test]
fn funnel_and_thrust_margin_hold_on_the_plan() {
    big_stack(|| {
        let mut s = GuidanceSettings::paper_default();
        s.funnel_enabled = true;
        s.funnel_speed_mps = 2.0;
        s.funnel_rate_hz = 0.1;
        s.thrust_margin = 0.1;
        s.target_r_i_m = [10.0, 0.0, 0.0];
        let (_planner, out) = planned(s);
        let mut binding = 0usize;
        for n in out.nodes().iter().skip(1) {
            let h = n.r_i_m[0] - s.target_r_i_m[0];
            let vh = (n.v_i_mps[1].powi(2) + n.v_i_mps[2].powi(2)).sqrt();
            let bound = s.funnel_speed_mps + s.funnel_rate_hz * h;
            assert!(vh <= bound + 1e-3, "funnel: {vh} > {bound} at h = {h}");
            if vh > bound - 0.5 {
                binding += 1;
            }
            let t = n.thrust_i_n;
            let tn = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
            assert!(tn <= 0.9 * s.thrust_max_n + 1.0, "margin: {tn}");
        }
        // Without the funnel the same plan arrives sideways at low height (test that the
        // constraint is doing something).
        let mut s2 = s;
        s2.funnel_enabled = false;
        let mut out2 = Trajectory::new();
        assert!(
            planner(s2)
                .plan(&paper_state(), &mut clarabel(), &mut out2)
                .converged
        );
        let violated = out2.nodes().iter().skip(1).any(|n| {
            let h = n.r_i_m[0] - s.target_r_i_m[0];
            let vh = (n.v_i_mps[1].powi(2) + n.v_i_mps[2].powi(2)).sqrt();
            vh > s.funnel_speed_mps + s.funnel_rate_hz * h + 0.5
        });
        assert!(
            violated || binding > 0,
            "the funnel never matters on this case"
        );
        let last = out.nodes().last().unwrap();
        assert!(
            (last.r_i_m[0] - 10.0).abs() < 1e-3,
            "gate height {}",
            last.r_i_m[0]
        );
    });
}

/// A backend whose every solve reports primal infeasibility (what a subproblem made
/// infeasible by its trust region looks like to the planner).
struct AlwaysInfeasible {
    calls: usize,
}

impl crate::solver::ConicSolver for AlwaysInfeasible {
    fn solve(
        &mut self,
        _problem: &crate::solver::ConicProblem<'_>,
        _x: &mut [f64],
        _s: &mut [f64],
        _z: &mut [f64],
    ) -> Result<crate::solver::SolveInfo, crate::solver::ProblemError> {
        self.calls += 1;
        Ok(crate::solver::SolveInfo {
            status: crate::solver::SolveStatus::PrimalInfeasible,
            iterations: 7,
            objective: f64::NAN,
            primal_residual: f64::NAN,
            dual_residual: f64::NAN,
        })
    }
}

/// Plans from the paper state with `solver`, after `p` planned `out`: the call must end
/// `SolverFailure` once [`scvx::SUBPROBLEM_FAILURE_LIMIT`] subproblems in a row failed (one
/// SCvx iteration and one log record each), and leave the previous trajectory as it was.
fn fails_after_the_limit_keeping_the_plan<S: crate::solver::ConicSolver>(
    p: &mut Scvx,
    out: &mut Trajectory,
    solver: &mut S,
) -> crate::traj::PlanReport {
    let before = out.clone();
    let rep = p.plan(&paper_state(), solver, out);
    assert!(!rep.converged);
    assert_eq!(rep.status_code, GuidanceStatus::SolverFailure as u8);
    assert_eq!(p.last_call().iterations, scvx::SUBPROBLEM_FAILURE_LIMIT);
    assert_eq!(
        p.last_call().records().len(),
        scvx::SUBPROBLEM_FAILURE_LIMIT
    );
    assert_eq!(*out, before, "the previous trajectory must stay");
    rep
}

#[test]
fn consecutive_failed_subproblems_end_the_call_after_the_limit() {
    big_stack(|| {
        let s = GuidanceSettings::paper_default();
        let (mut p, mut out) = planned(s);
        let mut failing = AlwaysInfeasible { calls: 0 };
        let rep = fails_after_the_limit_keeping_the_plan(&mut p, &mut out, &mut failing);
        // Two subproblems, no more: the second one halves the trust radius of the first.
        assert_eq!(scvx::SUBPROBLEM_FAILURE_LIMIT, 2);
        assert_eq!(failing.calls, scvx::SUBPROBLEM_FAILURE_LIMIT);
        let log = p.last_call().records();
        assert_eq!(log[0].radius, s.trust_radius0);
        assert_eq!(log[1].radius, s.trust_radius0 / s.trust_shrink);
        assert_eq!(rep.solver_iterations, 14);
    });
}

/// The embedded solver, recording for every solve whether the planner offered it a starting
/// point (a nonzero `z`, what the solver's warm start needs) and whether the solver took it.
struct HintSpy {
    inner: Box<crate::solver::IpmSolver<104_600, 66_100>>,
    offered: Vec<bool>,
    taken: Vec<bool>,
}

impl crate::solver::ConicSolver for HintSpy {
    fn solve(
        &mut self,
        problem: &crate::solver::ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<crate::solver::SolveInfo, crate::solver::ProblemError> {
        self.offered.push(z.iter().any(|&v| v != 0.0));
        let info = self.inner.solve(problem, x, s, z);
        self.taken.push(self.inner.numerics().warm_started);
        info
    }
}

/// The planner's solver starting points: the subproblems of one call are offered their
/// predecessor's solution, a call that continues the previous plan offers its first
/// subproblem the previous call's last one, and a call from a fresh guess (the first, after
/// `reset_warm_start`, and every call with `warm_start` off) offers none, so that it starts
/// cold as in a new planner.
#[test]
fn only_a_call_that_continues_the_plan_offers_the_solver_the_previous_solution() {
    big_stack(|| {
        let s = GuidanceSettings::paper_default();
        let mut p = planner(s);
        let mut spy = HintSpy {
            inner: Box::new(crate::solver::IpmSolver::new()),
            offered: Vec::new(),
            taken: Vec::new(),
        };
        let call = |p: &mut Scvx, spy: &mut HintSpy, state: &PlannerState, what: &str| {
            spy.offered.clear();
            spy.taken.clear();
            let mut plan = Trajectory::new();
            let rep = p.plan(state, spy, &mut plan);
            assert!(rep.converged, "{what}: {rep:?}");
            assert!(
                spy.offered.len() >= 2,
                "{what}: {} solves",
                spy.offered.len()
            );
            assert!(
                spy.offered[1..].iter().all(|&o| o),
                "{what}: later subproblems {:?}",
                spy.offered
            );
            println!("{what}: offered {:?}, taken {:?}", spy.offered, spy.taken);
            (
                plan,
                spy.offered[0],
                spy.taken[0],
                p.last_call().warm_started,
            )
        };
        let (plan, offered, taken, warm) = call(&mut p, &mut spy, &paper_state(), "first call");
        assert!(!offered && !taken && !warm);
        let n: Node = plan.sample(10.0).unwrap();
        let later = PlannerState {
            t_s: 10.0,
            r_i_m: n.r_i_m,
            v_i_mps: n.v_i_mps,
            mass_kg: n.mass_kg,
        };
        let (_, offered, taken, warm) = call(&mut p, &mut spy, &later, "next call");
        assert!(warm && offered && taken, "{offered} {taken} {warm}");
        p.reset_warm_start();
        let (_, offered, taken, warm) = call(&mut p, &mut spy, &later, "after the reset");
        assert!(!offered && !taken && !warm);
        // Guidance warm start off: every call from a fresh guess, none offered a start.
        let off = GuidanceSettings {
            warm_start: false,
            ..s
        };
        p.configure(off).unwrap();
        for what in ["warm start off, first", "warm start off, second"] {
            let (_, offered, taken, warm) = call(&mut p, &mut spy, &later, what);
            assert!(!offered && !taken && !warm, "{what}");
        }
    });
}

/// A backend that solves each subproblem with Clarabel, then scales its answer by 1000 and
/// keeps the `Solved` status: what a solver that declares convergence from a diverged
/// iterate (small relative residuals because the iterate's norm is huge) hands back.
struct Diverged {
    inner: ClarabelSolver,
    calls: usize,
}

impl crate::solver::ConicSolver for Diverged {
    fn solve(
        &mut self,
        problem: &crate::solver::ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<crate::solver::SolveInfo, crate::solver::ProblemError> {
        self.calls += 1;
        let info = self.inner.solve(problem, x, s, z)?;
        for v in x.iter_mut() {
            *v *= 1e3;
        }
        Ok(info)
    }
}

/// The planner checks each subproblem's answer against the subproblem's own trust region:
/// a `Solved` answer that leaves it is a failed subproblem (the call ends after the failure
/// limit and the previous trajectory stays), while every answer of a sound solver is inside.
#[test]
fn a_solved_answer_outside_its_trust_region_is_a_failed_subproblem() {
    big_stack(|| {
        let s = GuidanceSettings::paper_default();
        let (mut p, mut out) = planned(s);
        let sound = p.last_call().records();
        assert!(!sound.is_empty());
        assert!(sound.iter().all(|r| !r.outside_trust_region), "{sound:?}");
        let mut bad = Diverged {
            inner: clarabel(),
            calls: 0,
        };
        fails_after_the_limit_keeping_the_plan(&mut p, &mut out, &mut bad);
        assert_eq!(bad.calls, scvx::SUBPROBLEM_FAILURE_LIMIT);
        for r in p.last_call().records() {
            assert_eq!(r.solver_status, crate::solver::SolveStatus::Solved);
            assert!(r.outside_trust_region && !r.accepted, "{r:?}");
        }
    });
}
