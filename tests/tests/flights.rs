//! End-to-end regression flights: the whole stack (plant, link, bus, flight software,
//! guidance, control) through `sil`, asserting landing figures and FDIR behaviour.
//!
//! Run in release (`cargo test --workspace --release`): each flight is about one second.

use fsw::bus::msg::{Event, FlightMode};
use sil::flight::{FlightRecord, Outcome};
use sil::fly_cmd::{SolverChoice, fly_scenario, fly_scenario_perturbed, load_scenario};

fn fly(overrides: &[&str]) -> FlightRecord {
    let sets: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let sc = load_scenario(None, &sets).expect("scenario");
    fly_scenario(&sc, sc.guidance.solver).expect("flight ran")
}

fn assert_landed(rec: &FlightRecord, what: &str) {
    let s = &rec.summary;
    assert!(
        s.success,
        "{what}: {:?}, miss {:.2} m, v {:?}, tilt {:.1} deg, safe {:.1} s",
        s.outcome, s.landing_error_m, s.touchdown_velocity_mps, s.tilt_deg, s.safe_time_s
    );
    assert_eq!(s.outcome, Outcome::Landed);
    assert!(s.landing_error_m <= 10.0 && s.touchdown_speed_error_mps <= 2.0);
    assert!(s.final_mass_kg >= 2750.0);
}

#[test]
fn nominal_default_scenario_lands() {
    let rec = fly(&[]);
    assert_landed(&rec, "nominal");
    let s = &rec.summary;
    // The flight software flew the nominal modes down to Terminal, guidance solved. The
    // flight ends at the plant's ground contact, at the landing sink rate: the touchdown
    // guard (stopped within 5 m of the ground) is for after contact, so the engine is
    // never cut above the pad by an altitude estimate that reads low.
    assert_eq!(s.final_mode, "Terminal");
    assert!(s.guidance.solves >= 3, "{} solves", s.guidance.solves);
    assert!(s.propellant_used_kg > 1000.0 && s.flight_time_s > 60.0);
    for m in [
        FlightMode::Configured,
        FlightMode::Armed,
        FlightMode::Descent,
        FlightMode::Terminal,
    ] {
        assert!(
            rec.events
                .iter()
                .any(|e| matches!(e.event, Event::ModeChange { to, .. } if to == m)),
            "no transition to {m:?}"
        );
    }
}

#[test]
fn same_scenario_and_seed_give_identical_outputs() {
    let a = fly(&[]);
    let b = fly(&[]);
    let strip = |r: &FlightRecord| {
        let mut v = serde_json::to_value(&r.summary).unwrap();
        v.as_object_mut().unwrap().remove("timing");
        v
    };
    assert_eq!(strip(&a), strip(&b));
    let scratch = tempfile::Builder::new()
        .prefix("rlv-det-")
        .tempdir()
        .unwrap();
    let dir = scratch.path();
    let opts = sil::report::ReportOptions {
        plots: false,
        ..Default::default()
    };
    sil::report::write_outputs(&a, &dir.join("a"), &opts).unwrap();
    sil::report::write_outputs(&b, &dir.join("b"), &opts).unwrap();
    let ta = std::fs::read(dir.join("a/telemetry.csv")).unwrap();
    let tb = std::fs::read(dir.join("b/telemetry.csv")).unwrap();
    assert!(ta.len() > 10_000);
    assert_eq!(ta, tb, "telemetry.csv must be byte-identical");
}

#[test]
fn bus_faults_ber_and_drops_still_land() {
    let rec = fly(&[
        "link.uplink.ber=1e-6",
        "link.uplink.drop_prob=0.01",
        "link.downlink.ber=1e-6",
        "link.downlink.drop_prob=0.01",
    ]);
    assert_landed(&rec, "BER 1e-6, 1 % drops");
    let bus = &rec.summary.bus;
    assert!(
        bus.dropped > 50,
        "the faults were injected: {} dropped",
        bus.dropped
    );
}

#[test]
fn garbage_on_the_uplink_is_counted_and_survived() {
    let rec = fly(&["sim.uplink_garbage_bytes_per_s=2000"]);
    assert_landed(&rec, "uplink garbage");
    let fsw_rx = rec.summary.bus.fsw_uplink;
    let errors = fsw_rx.crc_errors + fsw_rx.framing_errors + fsw_rx.decode_errors + fsw_rx.oversize;
    assert!(
        errors > 100,
        "the flight software counted the garbage: {fsw_rx:?}"
    );
}

#[test]
fn two_second_sensor_blackout_is_detected_and_flown_through() {
    let rec = fly(&["sim.sensor_blackout_start_s=50", "sim.sensor_blackout_s=2"]);
    // FDIR (docs/fdir.md): stale sensors raise fault 3 (SensorStale) and the estimate is
    // propagated; the blackout is shorter than the sensor-lost limit, so the flight goes on.
    let stale_raised = rec.events.iter().any(|e| {
        matches!(e.event, Event::Fault { active: true, .. }) && e.t_s >= 50.0 && e.t_s <= 53.0
    });
    assert!(
        stale_raised,
        "a fault was raised during the blackout: {:?}",
        rec.summary.faults_raised
    );
    assert_landed(&rec, "2 s sensor blackout");
}

#[test]
fn invalid_configuration_is_refused_and_no_flight_happens() {
    // Each value is inside its own range, but "sensor lost" must come after "sensor stale":
    // only the flight software's consistency check can refuse this, over the bus.
    let text = "[fsw.params]\n\"limits.stale_periods\" = 20\n\"limits.lost_periods\" = 10\n";
    let sc = sil::scenario::Scenario::parse(text, "inline.toml", &[]).expect("scenario parses");
    let rec = fly_scenario(&sc, SolverChoice::Clarabel).expect("the harness ran");
    let s = &rec.summary;
    assert_eq!(s.outcome, Outcome::ConfigRefused, "{s:?}");
    assert!(!s.success);
    let refusal = s.refusal.as_deref().unwrap_or_default();
    assert!(
        refusal.contains("limits.lost_periods"),
        "the Nack names the field: {refusal}"
    );
    assert!(rec.rows.is_empty(), "no flight");
}

/// The embedded solver lands `sc` with its landing error within 0.1 m of the Clarabel
/// flight's (the condition).
///
/// Measured (issue 9 part 10, docs/solver.md "Whole-flight checks"): differences 0.23 mm
/// (nominal), 0.14, 0.61, 0.28 and 0.17 mm (`rlv-perfect`, `-reference`, `-actual`,
/// `-adapted`). Before part 10 `rlv-actual` and `rlv-adapted`, which start in a plane of
/// symmetry, landed 0.41 and 0.38 m away from Clarabel's flights: the solver's rounding under
/// its old ordering (ties to the lowest index) took them out of the plane, which Clarabel's
/// flights and, since part 10, the embedded ones never leave. This check then had to fall
/// back on the envelope of Clarabel's flights under 1e-10 cost perturbations.
fn assert_embedded_flies_like_clarabel(
    sc: &sil::scenario::Scenario,
    label: &str,
) -> [FlightRecord; 2] {
    let clarabel = fly_scenario(sc, SolverChoice::Clarabel).expect("flight");
    let embedded = fly_scenario(sc, SolverChoice::Embedded).expect("flight");
    assert_landed(&embedded, label);
    assert_eq!(clarabel.summary.solver.as_deref(), Some("clarabel"));
    assert_eq!(embedded.summary.solver.as_deref(), Some("embedded"));
    let (a, b) = (
        clarabel.summary.landing_error_m,
        embedded.summary.landing_error_m,
    );
    assert!(
        (a - b).abs() < 0.1,
        "{label}: embedded {b} m, Clarabel {a} m"
    );
    [clarabel, embedded]
}

#[test]
fn embedded_solver_flies_the_nominal_case_like_clarabel() {
    let sc = load_scenario(None, &[]).expect("scenario");
    let [clarabel, embedded] = assert_embedded_flies_like_clarabel(&sc, "nominal");
    let (a, b) = (&clarabel.summary, &embedded.summary);
    for k in 0..3 {
        assert!((a.touchdown_velocity_mps[k] - b.touchdown_velocity_mps[k]).abs() < 0.2);
    }
    assert!((a.final_mass_kg - b.final_mass_kg).abs() < 10.0);
}

/// The SIL embedded solver is sized for the planner's largest node count (`MAX_NODES` = 64),
/// so a scenario may set any `guidance.nodes` the planner takes: the nominal flight at
/// K = 64 lands like Clarabel's (measured 9.34743 against 9.34741 m). Before the SIL workspace
/// covered K = 64 the solver refused these problems and the flight at K = 60 crashed.
#[test]
fn embedded_solver_flies_the_planners_largest_node_count_like_clarabel() {
    let nodes = format!("guidance.nodes={}", fsw::traj::MAX_NODES);
    let sc = load_scenario(None, &[nodes]).expect("scenario");
    let [clarabel, embedded] = assert_embedded_flies_like_clarabel(&sc, "nominal, K = 64");
    let (a, b) = (&clarabel.summary, &embedded.summary);
    // Every guidance call set up and ran (a refused problem fails every call), and as many
    // failed as in Clarabel's flight (none): before the solver undid steps taken on a
    // dynamically regularised factorisation, the call at t = 40.1 s ended NumericalError.
    assert!(b.guidance.solves > b.guidance.failures);
    assert_eq!(
        b.guidance.failures, a.guidance.failures,
        "failed guidance calls, embedded against Clarabel"
    );
}

/// One solve of a recorded flight: the embedded solver's outcome (or the refusal of the
/// problem) and, when asked for, Clarabel's on the same problem.
struct Recorded {
    embedded: Result<fsw::solver::SolveInfo, String>,
    clarabel: Option<fsw::solver::SolveInfo>,
}

/// The SIL embedded solver, recording every solve (and solving it with Clarabel as well
/// when `with_clarabel`).
struct Recorder {
    inner: Box<sil::fly_cmd::EmbeddedSolver>,
    with_clarabel: bool,
    log: std::sync::Arc<std::sync::Mutex<Vec<Recorded>>>,
}

impl fsw::solver::ConicSolver for Recorder {
    fn solve(
        &mut self,
        problem: &fsw::solver::ConicProblem<'_>,
        x: &mut [f64],
        s: &mut [f64],
        z: &mut [f64],
    ) -> Result<fsw::solver::SolveInfo, fsw::solver::ProblemError> {
        let clarabel = if self.with_clarabel {
            let (mut x2, mut s2, mut z2) = (x.to_vec(), s.to_vec(), z.to_vec());
            fsw::solver::ClarabelSolver::default()
                .solve(problem, &mut x2, &mut s2, &mut z2)
                .ok()
        } else {
            None
        };
        let r = self.inner.solve(problem, x, s, z);
        let embedded = r.as_ref().copied().map_err(|e| format!("{e:?}"));
        self.log
            .lock()
            .expect("log")
            .push(Recorded { embedded, clarabel });
        r
    }
}

/// Flies `sc` with the embedded solver under a [`Recorder`]; returns the record and the
/// solves.
fn fly_recorded(
    sc: &sil::scenario::Scenario,
    with_clarabel: bool,
) -> (FlightRecord, Vec<Recorded>) {
    let flight = sil::setup::from_scenario(sc).expect("setup");
    let g = flight.guidance;
    let log = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let t = log.clone();
    let rec = sil::flight::fly_built(&flight.setup, move || {
        (
            fsw::guidance::Scvx::new(g),
            Recorder {
                inner: Box::new(sil::fly_cmd::EmbeddedSolver::new()),
                with_clarabel,
                log: t,
            },
        )
    })
    .expect("flight");
    let solves = std::mem::take(&mut *log.lock().expect("log"));
    (rec, solves)
}

/// Every guidance SOCP of the nominal flight at K = 50 and at the planner's largest node
/// count ends `Solved`, as with Clarabel. Before issue 9 part 10 (the ordering's ties went to
/// the lowest index) 9 of the 32 at K = 50 and 13 of the 34 at K = 64 ended `AlmostSolved`:
/// their factorisation lost accuracy near the optimum (docs/solver.md, "Robustness at large
/// K").
#[test]
fn embedded_solver_solves_every_guidance_socp_of_the_large_node_count_flights() {
    for nodes in [50, fsw::traj::MAX_NODES] {
        let sc = load_scenario(None, &[format!("guidance.nodes={nodes}")]).expect("scenario");
        let (rec, solves) = fly_recorded(&sc, false);
        assert_landed(&rec, &format!("nominal, K = {nodes}"));
        let statuses: Vec<_> = solves
            .iter()
            .map(|r| r.embedded.as_ref().map(|i| i.status).map_err(Clone::clone))
            .collect();
        assert!(
            statuses.len() >= 20,
            "K = {nodes}: {} solves",
            statuses.len()
        );
        let not_solved: Vec<_> = statuses
            .iter()
            .enumerate()
            .filter(|(_, s)| **s != Ok(fsw::solver::SolveStatus::Solved))
            .collect();
        assert!(
            not_solved.is_empty(),
            "K = {nodes}: {} of {} SOCPs not Solved: {not_solved:?}",
            not_solved.len(),
            statuses.len()
        );
    }
}

/// Infeasible guidance SOCPs met in flight get the same verdict from both solvers. With the
/// approach funnel disabled, the re-plans of the default scenario's last seconds ask for
/// landings the vehicle can no longer reach; each such SOCP (6 measured) must end
/// `PrimalInfeasible` with the embedded solver as with Clarabel on the same problem, and
/// every other one `Solved` by both with objectives within 1e-6 (issue 9 part 11: a sweep of
/// 350 flights over the scenarios, node counts and optional constraints, docs/solver.md).
#[test]
fn embedded_solver_agrees_with_clarabel_on_every_solve_of_a_flight_with_infeasible_replans() {
    use fsw::solver::SolveStatus;
    let sc = load_scenario(None, &["guidance.funnel_enabled=false".to_string()]).expect("scenario");
    let (_, solves) = fly_recorded(&sc, true);
    let pairs: Vec<_> = solves
        .iter()
        .map(|r| match (&r.embedded, r.clarabel) {
            (Ok(e), Some(c)) => (*e, c),
            other => panic!("a solve was refused: {:?}", other.0),
        })
        .collect();
    let infeasible = pairs
        .iter()
        .filter(|(_, c)| c.status == SolveStatus::PrimalInfeasible)
        .count();
    assert!(
        infeasible >= 3 && pairs.len() >= 20,
        "Clarabel: {infeasible} infeasible of {} solves; the flight no longer probes the verdict",
        pairs.len()
    );
    for (k, (e, c)) in pairs.iter().enumerate() {
        assert_eq!(
            e.status, c.status,
            "solve {k}: embedded {e:?}, Clarabel {c:?}"
        );
        if e.status == SolveStatus::Solved {
            let rel = (e.objective - c.objective).abs()
                / e.objective.abs().max(c.objective.abs()).max(1.0);
            assert!(
                rel < 1e-6,
                "solve {k}: objectives {} and {}",
                e.objective,
                c.objective
            );
        }
    }
}

/// An off-nominal flight whose late SOCPs defeated elimination: `rlv-reference` planned
/// with 20 nodes. With the cone blocks eliminated (issue 9 part 10) one of its 310 solves
/// ended `AlmostSolved` (`socp_0074`: 3 to 18 cone pivots lost to rounding per late
/// factorisation); with their closed form (part 11) every solve gets Clarabel's status on
/// the same problem, `Solved` or `PrimalInfeasible` (docs/solver.md, "Robustness"). Since
/// the deeper checked refinement and the retry (parts 19 and 21) the flight passes with the
/// closed form off as well (checked in part 23); the closed form's path through the solver
/// is guarded by `the_cone_blocks_closed_form_is_taken_near_the_optimum_and_can_be_switched_off`
/// (`tools/tests/socp_vs_clarabel.rs`).
#[test]
fn embedded_solver_matches_clarabel_on_every_solve_of_an_off_nominal_flight() {
    let case = sil::cases_cmd::CASES
        .iter()
        .find(|c| c.label == "rlv-reference")
        .expect("built-in case");
    let sc = sil::scenario::Scenario::parse(
        case.scenario,
        "rlv-reference",
        &["guidance.nodes=20".to_string()],
    )
    .expect("scenario");
    let (_, solves) = fly_recorded(&sc, true);
    assert!(solves.len() >= 100, "{} solves", solves.len());
    for (k, r) in solves.iter().enumerate() {
        let (e, c) = match (&r.embedded, r.clarabel) {
            (Ok(e), Some(c)) => (*e, c),
            other => panic!("solve {k} was refused: {:?}", other.0),
        };
        assert_eq!(
            e.status, c.status,
            "solve {k}: embedded {e:?}, Clarabel {c:?}"
        );
    }
}

#[test]
fn embedded_solver_flies_the_four_rlv_mode_cases_like_clarabel() {
    for label in ["rlv-perfect", "rlv-reference", "rlv-actual", "rlv-adapted"] {
        let case = sil::cases_cmd::CASES
            .iter()
            .find(|c| c.label == label)
            .expect("built-in case");
        let sc = sil::scenario::Scenario::parse(case.scenario, label, &[]).expect("scenario");
        assert_embedded_flies_like_clarabel(&sc, label);
    }
}

#[test]
fn sub_tolerance_cost_perturbations_leave_the_nominal_flight_within_its_floor() {
    // The probe itself: a 1e-10 cost perturbation changes the flight (the probe is live)
    // but stays within the nominal flight's measured floor (it is a numerical, not a
    // physical, change).
    let sc = load_scenario(None, &[]).expect("scenario");
    let base = fly_scenario(&sc, SolverChoice::Clarabel).expect("flight");
    let p = sil::perturb::CostPerturbation::new(1e-10, 1).expect("valid perturbation");
    let moved = fly_scenario_perturbed(&sc, SolverChoice::Clarabel, Some(p)).expect("flight");
    assert_eq!(
        moved.summary.cost_perturbation,
        Some(p),
        "recorded in the summary"
    );
    assert_eq!(base.summary.cost_perturbation, None);
    let change = (moved.summary.landing_error_m - base.summary.landing_error_m).abs();
    assert!(change > 0.0 && change < 0.1, "change {change} m");
}

fn fly_case(label: &str) -> FlightRecord {
    let case = sil::cases_cmd::CASES
        .iter()
        .find(|c| c.label == label)
        .expect("built-in case");
    let sc = sil::scenario::Scenario::parse(case.scenario, label, &[]).expect("scenario");
    fly_scenario(&sc, sc.guidance.solver).expect("flight ran")
}

#[test]
fn four_paper_cases_land_in_the_rlv_mode() {
    // The paper's Tab. 6 and Tab. 7 cases flown with this project's design (tracking loop,
    // 2 s re-planning, aerodynamic cone, approach funnel, landing gate, thrust margin).
    for label in ["rlv-perfect", "rlv-reference", "rlv-actual", "rlv-adapted"] {
        let rec = fly_case(label);
        assert_landed(&rec, label);
        let s = &rec.summary;
        eprintln!(
            "{label}: miss {:.2} m, v {:?}, final mass {:.0} kg, {} solves, {} failures",
            s.landing_error_m,
            s.touchdown_velocity_mps,
            s.final_mass_kg,
            s.guidance.solves,
            s.guidance.failures
        );
    }
}

#[test]
fn paper_mode_cases_run_to_an_outcome() {
    // Paper mode (open-loop tracking, 0.1 Hz guidance): no success asserted, but each
    // flight ends in a ground contact or propellant exhaustion, never in a harness error
    // or a divergence, and its figures are recorded.
    for label in [
        "paper-perfect",
        "paper-reference",
        "paper-actual",
        "paper-adapted",
    ] {
        let rec = fly_case(label);
        let s = &rec.summary;
        assert!(
            matches!(
                s.outcome,
                Outcome::Landed | Outcome::Crashed | Outcome::OutOfPropellant
            ),
            "{label}: {:?}",
            s.outcome
        );
        assert!(s.flight_time_s > 30.0 && s.landing_error_m.is_finite());
        eprintln!(
            "{label}: {:?}, miss {:.1} m, v {:?}, final mass {:.0} kg",
            s.outcome, s.landing_error_m, s.touchdown_velocity_mps, s.final_mass_kg
        );
    }
}

#[test]
fn turbulence_and_a_gust_are_flown_through() {
    // Moderate Dryden turbulence and a 1-cosine gust (no mean wind): the default design
    // lands within the success envelope.
    let rec = fly(&[
        "plant.environment.turbulence.enabled=true",
        "plant.environment.turbulence.severity=moderate",
    ]);
    assert_landed(&rec, "moderate turbulence");
}

#[test]
fn windy_scenario_lands_with_the_wind_forecast() {
    // Power-law wind (7 m/s at 10 m, 19 m/s at 10 km), a 1-cosine gust and moderate
    // turbulence; guidance plans with the mean profile as its forecast.
    let sc = load_scenario(
        Some(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../scenarios/rlv-windy.toml"
        ))),
        &[],
    )
    .expect("scenario");
    let rec = fly_scenario(&sc, SolverChoice::Clarabel).expect("flight ran");
    assert_landed(&rec, "rlv-windy");
}

#[test]
fn an_altitude_reading_low_does_not_cut_the_engine_above_the_pad() {
    // A position sensor reading 2 m low: the vehicle still lands at the target sink rate
    // (with the earlier 0.5 m / 10 m/s touchdown guard it touched down at -8.5 m/s).
    let rec = fly(&["plant.sensors.position_bias_m=[-2,0,0]"]);
    assert_landed(&rec, "altitude bias -2 m");
    assert!((rec.summary.touchdown_velocity_mps[0] + 5.0).abs() < 0.5);
}
