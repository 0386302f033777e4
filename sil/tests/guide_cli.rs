//! `sil guide` end to end on the built-in scenario: figures, CSV and JSON written.
#![allow(clippy::unwrap_used)]

use sil::guide::{GuideOptions, run};

/// One solve of the built-in design (aerodynamic cone, funnel, 10 m landing gate) at
/// K = 20 into `dir`, with `solver` (`None`: the scenario's).
fn k20(dir: &std::path::Path, solver: Option<sil::fly_cmd::SolverChoice>) -> GuideOptions {
    GuideOptions {
        scenario: None,
        overrides: vec!["guidance.nodes=20".into()],
        json: false,
        out: dir.to_path_buf(),
        bench: false,
        bench_runs: 1,
        solver,
    }
}

#[test]
fn guide_writes_trajectory_and_summary() {
    let dir = std::env::temp_dir().join(format!("sil-guide-test-{}", std::process::id()));
    let opts = k20(&dir, None);
    run(&opts).unwrap();
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 21, "header + 20 nodes");
    assert!(lines[0].starts_with("t_s,r_x_m,"));
    let last: Vec<f64> = lines[20].split(',').map(|v| v.parse().unwrap()).collect();
    assert!(
        (last[1] - 10.0).abs() < 1e-3 && last[2].abs() < 1e-3 && (last[4] + 5.0).abs() < 1e-3,
        "ends at the landing gate, 10 m above the target: {last:?}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("guide.json")).unwrap()).unwrap();
    assert_eq!(summary["converged"], true);
    assert_eq!(summary["nodes"], 20);
    // The flight solver unless the scenario or `--solver` says otherwise.
    assert_eq!(summary["solver"], "embedded");
    assert!(summary["reintegration"]["miss_m"].as_f64().unwrap() < 1.0);
    for key in [
        "tf_s",
        "final_mass_kg",
        "max_virtual_control",
        "iterations",
        "constraint_violations",
        "timing",
    ] {
        assert!(!summary[key].is_null(), "missing {key}");
    }
    // A bad scenario key is an error naming it, not a panic.
    let bad = GuideOptions {
        overrides: vec!["guidance.nodes=200".into()],
        ..opts
    };
    let err = run(&bad).unwrap_err().to_string();
    assert!(err.contains("guidance.nodes"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--solver clarabel` plans the same trajectory as the default embedded solver: the
/// same SCvx iterations, and a time of flight and final mass within what the solvers'
/// 1e-6 relative objective agreement allows (measured: 1.3e-6 s and 1.0e-4 kg).
#[test]
fn both_solvers_plan_the_same_trajectory() {
    let mut plans = Vec::new();
    for solver in [None, Some(sil::fly_cmd::SolverChoice::Clarabel)] {
        let dir = std::env::temp_dir().join(format!(
            "sil-guide-solver-{}-{}",
            solver.map_or("default", |s| s.name()),
            std::process::id()
        ));
        run(&k20(&dir, solver)).unwrap();
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("guide.json")).unwrap())
                .unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        plans.push(s);
    }
    let (e, c) = (&plans[0], &plans[1]);
    assert_eq!(
        (e["solver"].as_str(), c["solver"].as_str()),
        (Some("embedded"), Some("clarabel"))
    );
    assert_eq!(e["iterations"], c["iterations"]);
    let d = |k: &str| (e[k].as_f64().unwrap() - c[k].as_f64().unwrap()).abs();
    assert!(d("tf_s") < 1e-4, "tf differs by {} s", d("tf_s"));
    assert!(
        d("final_mass_kg") < 1e-2,
        "final mass differs by {} kg",
        d("final_mass_kg")
    );
}

/// Clarabel's parametric-update path (the research notes' pitfall: presolve and dropped
/// zeros break `update_*`) works with the planner's fixed pattern and gives the same plan
/// as a fresh solver per SOCP.
#[test]
fn clarabel_setup_reuse_matches_fresh_solver() {
    use fsw::guidance::{GuidanceSettings, Scvx};
    use fsw::solver::{ClarabelSolver, SolverSettings};
    use fsw::traj::{PlannerState, Trajectory, TrajectoryPlanner};
    use sil::guide::{ReusingClarabel, with_big_stack};
    let (fresh, reused, count) = with_big_stack(|| {
        let state = PlannerState {
            t_s: 0.0,
            r_i_m: [25_000.0, -20_000.0, 0.0],
            v_i_mps: [-850.0, 1_200.0, 0.0],
            mass_kg: 12_000.0,
        };
        let s = GuidanceSettings::paper_default();
        let mut out = Trajectory::new();
        let mut planner = Box::new(Scvx::new(s));
        let a = planner.plan(
            &state,
            &mut ClarabelSolver::new(SolverSettings::default()),
            &mut out,
        );
        let mut reuse = ReusingClarabel::new(SolverSettings::default());
        let mut planner = Box::new(Scvx::new(s));
        let b = planner.plan(&state, &mut reuse, &mut out);
        (a, b, reuse.reused)
    })
    .unwrap();
    assert!(fresh.converged && reused.converged);
    assert!(count >= 3, "the update path was used {count} times");
    assert_eq!(fresh.iterations, reused.iterations);
    assert!(
        (fresh.final_mass_kg - reused.final_mass_kg).abs() < 0.05,
        "{fresh:?} {reused:?}"
    );
    assert!((fresh.tf_s - reused.tf_s).abs() < 1e-3);
}

/// A crosswind beyond the vehicle's crossrange (8 m/s north at 10 m, 22 m/s aloft, in the
/// forecast): the linearised subproblems keep needing virtual control far above the
/// tolerance, and the call ends `Infeasible` by the stagnation exit instead of running to
/// the 40-iteration limit.
#[test]
fn hopeless_crosswind_ends_infeasible_before_the_iteration_limit() {
    let dir = std::env::temp_dir().join(format!("sil-guide-wind-{}", std::process::id()));
    let opts = GuideOptions {
        scenario: None,
        overrides: vec![
            "plant.environment.wind.model=power_law".into(),
            "plant.environment.wind.ref_wind_mps=[0.0,0.0,8.0]".into(),
            "plant.environment.wind.ref_alt_m=10.0".into(),
            "plant.environment.wind.exponent=0.142857".into(),
            "plant.environment.wind.max_alt_m=10000.0".into(),
        ],
        json: false,
        out: dir.clone(),
        bench: false,
        bench_runs: 1,
        solver: None,
    };
    let err = run(&opts).unwrap_err().to_string();
    assert!(err.contains("Infeasible"), "{err}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("guide.json")).unwrap()).unwrap();
    let it = s["iterations"].as_u64().unwrap() as usize;
    assert!((8..40).contains(&it), "{it} iterations");
    // The rule that stopped it: over the last 6 solved subproblems the virtual control never
    // fell below 0.9 x the best before them, and stayed above 100 x vc_tol (1e-6).
    let vc: Vec<f64> = s["scvx_log"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["solver_status"] == "Solved")
        .map(|r| r["virtual_control"].as_f64().unwrap())
        .collect();
    let (before, last) = vc.split_at(vc.len() - 6);
    let best = before.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(last.iter().all(|v| *v >= 0.9 * best && *v > 1e-4), "{vc:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
