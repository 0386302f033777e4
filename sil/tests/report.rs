//! Tests of the flight outputs (`sil::report`): CSV layout and determinism, the summary JSON
//! contract (ARCHITECTURE.md section 7), PNG figures (decodable, right size, not blank, text
//! drawn), the human summary and the comparison table.
//!
//! One short real closed-loop flight (2 km up, 200 m/s down, 30 s cap) is flown once and
//! shared; the pure formatting tests use a synthetic record built by hand.

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use fsw::bus::msg::{Event, FlightMode, Telemetry};
use fsw::guidance::DragModel;
use fsw::guidance::scvx::Scvx;
use fsw::guidance::settings::GuidanceSettings;
use fsw::solver::ClarabelSolver;
use sil::flight::*;
use sil::report::csv::{EVENT_COLUMNS, TELEMETRY_COLUMNS, telemetry_csv};
use sil::report::*;

fn short_setup() -> FlightSetup {
    let mut plant = plant::PlantConfig::default();
    plant.aero.mode = plant::AeroMode::Constant;
    plant.initial.position_m = [2000.0, -150.0, 40.0];
    plant.initial.velocity_mps = [-200.0, 20.0, 0.0];
    plant.initial.mass_kg = 9000.0;
    let mut fsw = fsw::cfg::FlightConfig::defaults();
    {
        use fsw::cfg::ids;
        fsw.set(ids::GUIDANCE_OBJECTIVE, 0, 1.0).unwrap();
        fsw.set(ids::C_AERO_MODE, 0, 0.0).unwrap();
        fsw.set(ids::GUIDANCE_MAX_ITERATIONS, 0, 20.0).unwrap();
    }
    FlightSetup {
        name: "short".into(),
        plant,
        fsw,
        uplink: Default::default(),
        downlink: Default::default(),
        sim: SimConfig {
            t_max_s: 30.0,
            capture: true,
            ..SimConfig::default()
        },
        criteria: SuccessCriteria::default(),
        target_velocity_mps: [-5.0, 0.0, 0.0],
        dry_mass_kg: 2750.0,
        database: None,
        forecast_error: Default::default(),
    }
}

/// Flies the short flight. The planner holds its buffers inline: build it on a thread with
/// a large stack.
fn fly_short() -> FlightRecord {
    std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(|| {
            let setup = short_setup();
            let planner = Scvx::new(GuidanceSettings::paper_default());
            fly(&setup, planner, ClarabelSolver::default()).expect("the short flight runs")
        })
        .unwrap()
        .join()
        .unwrap()
}

/// The shared short flight.
fn flight() -> &'static FlightRecord {
    static REC: OnceLock<FlightRecord> = OnceLock::new();
    REC.get_or_init(fly_short)
}

#[test]
fn two_runs_give_identical_files_except_timing() {
    let a = flight();
    let b = fly_short();
    assert_eq!(telemetry_csv(&a.rows), telemetry_csv(&b.rows));
    assert_eq!(
        sil::report::csv::events_csv(&a.events),
        sil::report::csv::events_csv(&b.events)
    );
    let strip = |s: &FlightSummary| {
        let mut v: serde_json::Value = serde_json::from_str(&summary_json(s).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("timing").unwrap();
        serde_json::to_string_pretty(&v).unwrap()
    };
    assert_eq!(strip(&a.summary), strip(&b.summary));
    assert_eq!(a.capture_up, b.capture_up);
    assert_eq!(a.capture_down, b.capture_down);
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sil-report-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn atmosphere() -> plant::us76::Atmosphere {
    plant::us76::Atmosphere {
        temperature_k: 280.0,
        pressure_pa: 90_000.0,
        density_kgpm3: 1.1,
        speed_of_sound_mps: 335.0,
    }
}

fn synthetic_row(k: usize, with_tm: bool) -> Row {
    let t = k as f64 * 0.1;
    let mut state = VehicleStateExt::at(t);
    state.mass_kg = 9000.0 - 10.0 * t;
    let v = 200.0 - 5.0 * t;
    let diag = plant::Diagnostics {
        time_s: t,
        alt_m: state.r_i_m[0],
        airspeed_mps: v,
        alpha_rad: std::f64::consts::PI,
        beta_rad: 0.0,
        alpha_eff_rad: std::f64::consts::PI,
        mach: v / 335.0,
        q_dyn_pa: 0.5 * 1.1 * v * v,
        cd: 0.82,
        cl: 0.0,
        xcp_m: 6.9,
        xcg_m: 5.0,
        atmosphere: atmosphere(),
        wind_i_mps: [0.0; 3],
        aero_force_b_n: [0.0; 3],
        aero_force_i_n: [0.5 * 1.1 * v * v * 7.14 * 0.82, 0.0, 0.0],
        aero_moment_b_nm: [0.0; 3],
        thrust_b_n: [state.thrust_n, 0.0, 0.0],
        thrust_i_n: [state.thrust_n, 0.0, 0.0],
        thrust_moment_b_nm: [0.0; 3],
        mass_flow_kgps: 10.0,
        burning: true,
        propellant_exhausted: false,
        aero_clamps: Default::default(),
    };
    let telemetry = with_tm.then(|| Telemetry {
        mode: FlightMode::Descent,
        guidance_status: 0,
        guidance_solves: 1 + k as u32 / 10,
        guidance_failures: 0,
        guidance_iterations: 7,
        r_ref_i_m: [state.r_i_m[0] + 1.0, state.r_i_m[1], 0.0],
        v_ref_i_mps: [-v, 0.0, 0.0],
        thrust_ref_i_n: [150_000.0, 0.0, 0.0],
        attitude_error_rad: [0.01 * (t).sin(), -0.02 * (t).cos()],
        thrust_cmd_n: 150_000.0,
        gimbal_cmd_rad: [0.01, -0.01],
        mass_est_kg: state.mass_kg,
        faults: 0,
        roll_rate_rps: 0.0,
        estimate_age_us: 1000,
        rate_groups: Default::default(),
        uplink: Default::default(),
        config_hash: 0x1234_5678,
        sensor_rejects: 0,
        guidance_retries: 0,
        schedule_slot: 0,
        downlink_dropped: 0,
        uplink_dropped: 0,
    });
    Row {
        t_s: t,
        mode: if with_tm {
            FlightMode::Descent
        } else {
            FlightMode::Boot
        },
        state,
        diag,
        telemetry,
    }
}

/// Builds truth states for the synthetic record.
struct VehicleStateExt;
impl VehicleStateExt {
    fn at(t: f64) -> plant::VehicleState {
        plant::VehicleState {
            mass_kg: 9000.0,
            r_i_m: nalgebra::Vector3::new(2000.0 - 200.0 * t, -150.0 + 10.0 * t, 40.0 - t),
            v_i_mps: nalgebra::Vector3::new(-200.0 + 5.0 * t, 10.0, -1.0),
            q_bi: nalgebra::Vector4::new(0.0, 0.0, 0.0, 1.0),
            omega_b_rps: nalgebra::Vector3::new(0.001, 0.002, -0.001),
            thrust_n: 150_000.0 + 1000.0 * t,
            gimbal_y_rad: 0.01,
            gimbal_z_rad: -0.01,
        }
    }
}

fn synthetic_record(n: usize) -> FlightRecord {
    let rows: Vec<Row> = (0..n).map(|k| synthetic_row(k, k >= 3)).collect();
    let last = rows.last().unwrap().state;
    let summary = FlightSummary {
        scenario: "synthetic".into(),
        outcome: Outcome::Crashed,
        success: false,
        recovered: true,
        landing_error_m: 12.5,
        touchdown_velocity_mps: [-3.0, 0.5, 0.25],
        touchdown_speed_error_mps: 2.1,
        tilt_deg: 1.0,
        angular_rate_dps: 0.5,
        final_mass_kg: last.mass_kg,
        propellant_used_kg: 9000.0 - last.mass_kg,
        flight_time_s: rows.last().unwrap().t_s,
        max_dynamic_pressure_pa: 22_000.0,
        safe_time_s: 0.0,
        final_mode: "Touchdown".into(),
        refusal: None,
        solver: None,
        cost_perturbation: None,
        guidance: GuidanceSummary {
            solves: 5,
            failures: 1,
            mean_iterations: 6.5,
        },
        bus: BusSummary::default(),
        faults_raised: vec![],
        timing: Timing {
            real_time_factor: 3.0,
            ..Timing::default()
        },
    };
    FlightRecord {
        summary,
        rows,
        events: vec![
            EventRecord {
                t_s: -0.5,
                event: Event::ModeChange {
                    from: FlightMode::Configured,
                    to: FlightMode::Armed,
                    reason: 0,
                },
            },
            EventRecord {
                t_s: 1.25,
                event: Event::Fault {
                    code: 7,
                    active: true,
                    detail: 3,
                },
            },
        ],
        capture_up: vec![],
        capture_down: vec![],
        trace_steps: vec![],
    }
}

// ---------------------------------------------------------------- CSV ---------------------

#[test]
fn telemetry_csv_header_and_rows() {
    let rec = synthetic_record(25);
    let text = telemetry_csv(&rec.rows);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + rec.rows.len());
    assert_eq!(lines[0], TELEMETRY_COLUMNS.join(","));
    assert!(lines[0].starts_with("t_s,mode,r_x_m,r_y_m,r_z_m,v_x_mps"));
    for (i, l) in lines.iter().enumerate() {
        assert_eq!(
            l.split(',').count(),
            TELEMETRY_COLUMNS.len(),
            "line {i} has the wrong field count: {l}"
        );
    }
    // Rows without telemetry: the telemetry columns are empty; with it, they are filled.
    let col = |name: &str| TELEMETRY_COLUMNS.iter().position(|c| *c == name).unwrap();
    let f0: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(f0[col("r_ref_x_m")], "");
    assert_eq!(f0[col("guidance_solves")], "");
    assert_eq!(f0[col("mode")], "Boot");
    let f5: Vec<&str> = lines[6].split(',').collect();
    assert_eq!(f5[col("mode")], "Descent");
    assert_eq!(f5[col("guidance_solves")], "1");
    // Values round-trip exactly.
    let row = &rec.rows[5];
    let parse = |name: &str| f5[col(name)].parse::<f64>().unwrap();
    assert_eq!(parse("t_s"), row.t_s);
    assert_eq!(parse("r_x_m"), row.state.r_i_m[0]);
    assert_eq!(parse("q_w"), row.state.q_bi[3]);
    assert_eq!(parse("omega_y_rps"), row.state.omega_b_rps[1]);
    assert_eq!(parse("mass_kg"), row.state.mass_kg);
    assert_eq!(parse("aero_x_n"), row.diag.aero_force_i_n[0]);
    let tm = row.telemetry.unwrap();
    assert_eq!(parse("r_ref_x_m"), tm.r_ref_i_m[0]);
    assert_eq!(parse("v_ref_x_mps"), tm.v_ref_i_mps[0]);
    assert_eq!(parse("att_err_yaw_rad"), tm.attitude_error_rad[1]);
}

#[test]
fn telemetry_floats_round_trip_for_awkward_values() {
    let mut rec = synthetic_record(4);
    let awkward = [
        0.1 + 0.2,
        1e-300,
        -2.5e-9,
        123456789.0123,
        f64::MIN_POSITIVE,
    ];
    for (r, x) in rec.rows.iter_mut().zip(awkward) {
        r.state.r_i_m[1] = x;
    }
    let text = telemetry_csv(&rec.rows);
    for (line, x) in text.lines().skip(1).zip(awkward) {
        let v: f64 = line.split(',').nth(3).unwrap().parse().unwrap();
        assert_eq!(v.to_bits(), x.to_bits(), "{line}");
    }
}

#[test]
fn events_csv_layout() {
    let rec = synthetic_record(5);
    let text = sil::report::csv::events_csv(&rec.events);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], EVENT_COLUMNS.join(","));
    assert_eq!(lines[1], "-0.5,mode_change,Configured,Armed,0,,,");
    assert_eq!(lines[2], "1.25,fault,,,,7,true,3");
    for l in &lines {
        assert_eq!(l.split(',').count(), EVENT_COLUMNS.len());
    }
}

// ---------------------------------------------------------------- summary -----------------

const SECTION7_FIELDS: [&str; 17] = [
    "scenario",
    "outcome",
    "success",
    "landing_error_m",
    "touchdown_velocity_mps",
    "touchdown_speed_error_mps",
    "tilt_deg",
    "angular_rate_dps",
    "final_mass_kg",
    "propellant_used_kg",
    "flight_time_s",
    "max_dynamic_pressure_pa",
    "guidance",
    "bus",
    "timing",
    "recovered",
    "safe_time_s",
];

#[test]
fn summary_json_has_every_contract_field() {
    let rec = synthetic_record(10);
    let text = summary_json(&rec.summary).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let o = v.as_object().unwrap();
    for f in SECTION7_FIELDS {
        assert!(o.contains_key(f), "summary.json lacks `{f}`");
    }
    for f in ["solves", "failures", "mean_iterations"] {
        assert!(o["guidance"].get(f).is_some(), "guidance lacks `{f}`");
    }
    for f in ["frames_up", "frames_down", "crc_errors", "dropped"] {
        assert!(o["bus"].get(f).is_some(), "bus lacks `{f}`");
    }
    let outcome = o["outcome"].as_str().unwrap();
    assert!(
        [
            "landed",
            "crashed",
            "out_of_propellant",
            "diverged",
            "timeout"
        ]
        .contains(&outcome),
        "{outcome}"
    );
    assert_eq!(o["touchdown_velocity_mps"].as_array().unwrap().len(), 3);
    // Key order is the declaration order (deterministic), and the text ends in a newline.
    let pos = |k: &str| text.find(&format!("\"{k}\"")).unwrap();
    assert!(pos("scenario") < pos("outcome") && pos("outcome") < pos("timing"));
    assert!(text.ends_with("}\n"));
    assert_eq!(text, summary_json(&rec.summary).unwrap());
    // A diverged flight's non-finite figures are written as null, not refused.
    let mut bad = rec.summary.clone();
    bad.landing_error_m = f64::NAN;
    bad.tilt_deg = f64::INFINITY;
    let v: serde_json::Value = serde_json::from_str(&summary_json(&bad).unwrap()).unwrap();
    assert!(v["landing_error_m"].is_null() && v["tilt_deg"].is_null());
}

#[test]
fn human_summary_mentions_the_key_figures() {
    let rec = synthetic_record(10);
    let s = human_summary(&rec.summary);
    for needle in [
        "synthetic: crashed",
        "landing error 12.50 m",
        "[-3.00, 0.50, 0.25] m/s",
        "final mass",
        "flight time 0.90 s",
        "guidance 5 solves, 1 failures",
        "real-time factor 3.0",
        "recovery circle",
    ] {
        assert!(s.contains(needle), "`{needle}` not in:\n{s}");
    }
    assert!(!s.contains("faults raised"), "no fault was raised:\n{s}");
}

#[test]
fn human_summary_names_the_faults_raised() {
    let mut rec = synthetic_record(10);
    rec.summary.faults_raised = vec![7, 2, 99];
    let s = human_summary(&rec.summary);
    let needle =
        "faults raised: ActuatorSaturation (code 7), SensorStale (code 2), unknown (code 99)";
    assert!(s.contains(needle), "`{needle}` not in:\n{s}");
}

#[test]
fn comparison_table_lists_each_case_beside_the_paper() {
    let a = synthetic_record(10);
    let mut b = synthetic_record(12);
    b.summary.outcome = Outcome::Landed;
    b.summary.success = true;
    b.summary.landing_error_m = 0.375;
    let t = comparison_table(&[
        CaseLine {
            label: "perfect aerodynamics",
            summary: &a.summary,
            paper: "recovered, ~0 m",
        },
        CaseLine {
            label: "actual | aerodynamics",
            summary: &b.summary,
            paper: "recovered, ~300 m",
        },
    ]);
    let lines: Vec<&str> = t.lines().collect();
    assert_eq!(lines.len(), 4, "{t}");
    assert!(lines[0].contains("landing error [m]") && lines[0].contains("paper result"));
    assert!(lines[1].starts_with("| ---") && lines[1].contains("-: |"));
    assert!(lines[2].contains("perfect aerodynamics") && lines[2].contains("| crashed"));
    assert!(lines[2].contains("12.50") && lines[2].contains("recovered, ~0 m"));
    assert!(lines[3].contains("actual / aerodynamics") && lines[3].contains("| yes"));
    assert!(lines[3].contains("0.38") && lines[3].contains("~300 m"));
    // Every line has the same column structure.
    let bars = |l: &str| l.matches('|').count();
    assert!(lines.iter().all(|l| bars(l) == bars(lines[0])), "{t}");
    // All lines are equally wide (aligned for a terminal).
    assert!(
        lines
            .iter()
            .all(|l| l.chars().count() == lines[0].chars().count()),
        "{t}"
    );
}

// ---------------------------------------------------------------- PNG ---------------------

/// Decodes `path`, checks the signature and size, and returns the fraction of pixels that
/// differ from the white background.
fn check_png(path: &Path, size: (u32, u32)) -> f64 {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} is not a PNG",
        path.display()
    );
    let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
        .unwrap()
        .to_rgb8();
    assert_eq!(img.dimensions(), size, "{}", path.display());
    let non_white = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    non_white as f64 / (size.0 as f64 * size.1 as f64)
}

/// Fraction of non-white pixels in a box of the image (to see that a title was drawn).
fn ink_in(path: &Path, x0: u32, y0: u32, w: u32, h: u32) -> usize {
    let img = image::open(path).unwrap().to_rgb8();
    let mut n = 0;
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            if img.get_pixel(x, y).0 != [255, 255, 255] {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn synthetic_record_writes_every_file() {
    let rec = synthetic_record(60);
    let dir = tmp_dir("synthetic");
    let opts = ReportOptions {
        size_px: (900, 600),
        guidance_aero: Some(GuidanceAero {
            s_ref_m2: 7.14,
            c_aero: CAero::Model(DragModel::Constant(0.82)),
        }),
        ..ReportOptions::default()
    };
    let w = write_outputs(&rec, &dir, &opts).unwrap();
    let names: Vec<String> = w
        .files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "summary.json",
            "telemetry.csv",
            "events.csv",
            "trajectory.png",
            "states.png",
            "propulsion.png",
            "attitude.png",
            "aero_loads.png"
        ]
    );
    for p in &w.files {
        assert!(p.exists(), "{}", p.display());
    }
    let sizes = [(900, 400), (900, 600), (900, 600), (900, 600), (900, 400)];
    for (p, size) in w.files[3..].iter().zip(sizes) {
        let ink = check_png(p, size);
        assert!(ink > 0.01 && ink < 0.6, "{}: {ink}", p.display());
        // The title band at the top holds text.
        assert!(
            ink_in(p, size.0 / 4, 0, size.0 / 2, 30) > 50,
            "{}: no title text",
            p.display()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn guidance_model_force_matches_the_plant_for_the_same_coefficient() {
    // The synthetic plant force is exactly 1/2 rho v^2 S C_D with C_D = 0.82, S = 7.14.
    let rec = synthetic_record(20);
    let g = GuidanceAero {
        s_ref_m2: 7.14,
        c_aero: CAero::Model(DragModel::Constant(0.82)),
    };
    for r in &rec.rows {
        let plant = r.diag.aero_force_i_n[0];
        assert!((g.force_n(r) - plant).abs() <= 1e-9 * plant, "{}", r.t_s);
    }
    // A Mach-switched model picks the coefficient by the row's Mach number.
    let sw = GuidanceAero {
        s_ref_m2: 1.0,
        c_aero: CAero::Model(DragModel::MachSwitched {
            supersonic: 2.0,
            subsonic: 1.7,
            width: 0.0,
        }),
    };
    let mut row = rec.rows[0].clone();
    row.diag.mach = 1.5;
    assert_eq!(sw.coefficient(&row), 2.0);
    row.diag.mach = 0.5;
    assert_eq!(sw.coefficient(&row), 1.7);
    let cb = GuidanceAero {
        s_ref_m2: 2.0,
        c_aero: CAero::Callback(Arc::new(|r: &Row| r.diag.mach)),
    };
    row.diag.airspeed_mps = 10.0;
    assert!((cb.force_n(&row) - 55.0).abs() < 1e-12);
    // From a configuration: mode 0 gives its fixed value, mode 2 needs a callback.
    let mut c = fsw::cfg::FlightConfig::defaults().guidance();
    c.c_aero_mode = 0;
    let g = GuidanceAero::from_config(&c).unwrap();
    assert_eq!(g.coefficient(&row), c.c_aero_fixed);
    assert_eq!(g.s_ref_m2, c.ref_area_m2);
    c.c_aero_mode = 2;
    assert!(GuidanceAero::from_config(&c).is_none());
    // From bound planner settings, every mode; the adapted one reads the C_D table.
    let mut s = GuidanceSettings::paper_default();
    s.cd_table = fsw::guidance::CdTable::from_points(&[(0.5, 1.0), (1.5, 2.0)]).unwrap();
    s.c_aero = fsw::guidance::CAeroMode::Adapted;
    let g = GuidanceAero::from_settings(&s);
    assert_eq!(g.s_ref_m2, s.s_ref_m2);
    row.diag.mach = 1.0;
    assert!((g.coefficient(&row) - 1.5).abs() < 1e-12);
    row.diag.mach = 3.0;
    assert_eq!(g.coefficient(&row), 2.0);
    s.c_aero = fsw::guidance::CAeroMode::Fixed(0.82);
    assert_eq!(GuidanceAero::from_settings(&s).coefficient(&row), 0.82);
    let bound = fsw::guidance::bind::settings_from_config(
        &GuidanceSettings::paper_default(),
        &fsw::cfg::FlightConfig::defaults().guidance(),
    )
    .unwrap();
    let from_cfg = GuidanceAero::from_config(&fsw::cfg::FlightConfig::defaults().guidance());
    if let Some(fc) = from_cfg {
        let fs = GuidanceAero::from_settings(&bound);
        for m in [0.3, 0.99, 1.0, 1.01, 2.0, 5.0] {
            row.diag.mach = m;
            assert_eq!(fc.coefficient(&row), fs.coefficient(&row), "Mach {m}");
        }
    }
}

#[test]
fn bad_options_and_inputs_are_refused_with_a_name() {
    let rec = synthetic_record(5);
    let dir = tmp_dir("bad");
    let e = write_outputs(
        &rec,
        &dir,
        &ReportOptions {
            size_px: (10, 600),
            ..ReportOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("size_px"), "{e}");
    let e = write_outputs(
        &rec,
        &dir,
        &ReportOptions {
            guidance_aero: Some(GuidanceAero {
                s_ref_m2: f64::NAN,
                c_aero: CAero::Model(DragModel::Constant(1.0)),
            }),
            ..ReportOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("guidance_aero.s_ref_m2"), "{e}");
    let e = write_comparison(&[], &dir, &ComparisonOptions::default()).unwrap_err();
    assert!(e.to_string().contains("no flights"), "{e}");
    // A directory that cannot be created is named in the error.
    let file = dir.with_extension("file");
    std::fs::write(&file, b"x").unwrap();
    let e = write_outputs(&rec, &file.join("sub"), &ReportOptions::default()).unwrap_err();
    assert!(e.to_string().contains(&*file.to_string_lossy()), "{e}");
    let _ = std::fs::remove_file(&file);
    let _ = std::fs::remove_dir_all(&dir);
}

// ---------------------------------------------------------------- real flight -------------

#[test]
fn real_flight_outputs_are_deterministic_and_complete() {
    let rec = flight();
    assert!(rec.rows.len() > 20, "only {} rows", rec.rows.len());
    let d1 = tmp_dir("fly1");
    let d2 = tmp_dir("fly2");
    let opts = ReportOptions {
        size_px: (800, 600),
        guidance_aero: GuidanceAero::from_config(&short_setup().fsw.guidance()),
        ..ReportOptions::default()
    };
    let w1 = write_outputs(rec, &d1, &opts).unwrap();
    let w2 = write_outputs(
        rec,
        &d2,
        &ReportOptions {
            plots: false,
            ..opts.clone()
        },
    )
    .unwrap();
    // Byte-identical data files from two writes of one record.
    for f in [
        "summary.json",
        "telemetry.csv",
        "events.csv",
        "uplink.bin",
        "downlink.bin",
    ] {
        let a = std::fs::read(d1.join(f)).unwrap();
        let b = std::fs::read(d2.join(f)).unwrap();
        assert!(!a.is_empty(), "{f} is empty");
        assert_eq!(a, b, "{f} differs between two writes");
    }
    assert_eq!(w1.files.len(), 10);
    assert_eq!(w2.files.len(), 5);
    // 10 Hz rows: one CSV line each, times 0.1 s apart.
    let csv = std::fs::read_to_string(d1.join("telemetry.csv")).unwrap();
    assert_eq!(csv.lines().count(), rec.rows.len() + 1);
    let times: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    for w in times.windows(2) {
        assert!((w[1] - w[0] - 0.1).abs() < 1e-6, "{w:?}");
    }
    // The summary on disk is the record's summary.
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d1.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["scenario"], "short");
    assert_eq!(
        v["final_mass_kg"].as_f64().unwrap(),
        rec.summary.final_mass_kg
    );
    for f in SECTION7_FIELDS {
        assert!(v.get(f).is_some(), "{f}");
    }
    // Analytic check of the Fig. 9 model: the plant flies constant aerodynamics (C_D = 0.82,
    // C_L = 0, S = 7.14 m^2) and guidance is configured with c_aero = 0.82 on the same area,
    // so the modelled load equals the plant's aerodynamic force on every row.
    let g = opts.guidance_aero.as_ref().unwrap();
    assert_eq!(g.s_ref_m2, 7.14);
    let mut checked = 0;
    for r in &rec.rows {
        let plant_n = r
            .diag
            .aero_force_i_n
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        let model_n = g.force_n(r);
        assert!(
            (plant_n - model_n).abs() <= 1e-9 * plant_n.max(1.0),
            "t = {} s: plant {plant_n} N, model {model_n} N",
            r.t_s
        );
        checked += usize::from(plant_n > 1e3);
    }
    assert!(checked > 20, "the flight saw too little aerodynamic load");
    // The captures are the record's bytes.
    assert_eq!(
        std::fs::read(d1.join("uplink.bin")).unwrap(),
        rec.capture_up
    );
    for name in [
        "trajectory.png",
        "states.png",
        "propulsion.png",
        "attitude.png",
        "aero_loads.png",
    ] {
        let p = d1.join(name);
        let size = if name == "trajectory.png" || name == "aero_loads.png" {
            (800, 400)
        } else {
            (800, 600)
        };
        let ink = check_png(&p, size);
        assert!(ink > 0.01, "{name} looks blank ({ink})");
    }
    let _ = std::fs::remove_dir_all(&d1);
    let _ = std::fs::remove_dir_all(&d2);
}

#[test]
fn comparison_figures_are_written() {
    let real = flight();
    let synth = synthetic_record(80);
    let dir = tmp_dir("cases");
    let opts = ComparisonOptions {
        target_velocity_mps: [-5.0, 0.0, 0.0],
        size_px: (700, 500),
        ..ComparisonOptions::default()
    };
    let w = write_comparison(
        &[("short flight", real), ("synthetic", &synth)],
        &dir,
        &opts,
    )
    .unwrap();
    let names: Vec<String> = w
        .files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "cases_trajectory.png",
            "cases_position_error.png",
            "cases_velocity_error.png",
            "cases_mass.png"
        ]
    );
    for p in &w.files {
        let ink = check_png(p, (700, 500));
        assert!(ink > 0.01, "{}: {ink}", p.display());
        // Two colours of the palette appear (one line per case).
        let img = image::open(p).unwrap().to_rgb8();
        for c in &sil::report::plots::PALETTE[..2] {
            assert!(
                img.pixels().any(|px| px.0 == [c.0, c.1, c.2]),
                "{}: colour {c:?} missing",
                p.display()
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn write_cases_writes_figures_and_the_table() {
    let a = synthetic_record(30);
    let mut b = synthetic_record(40);
    b.summary.scenario = "other".into();
    let dir = tmp_dir("write-cases");
    let model = GuidanceAero {
        s_ref_m2: 7.14,
        c_aero: CAero::Model(DragModel::Constant(1.0)),
    };
    let (w, table) = write_cases(
        &[
            Case {
                label: "a",
                record: &a,
                paper: "paper A",
                guidance_aero: Some(&model),
            },
            Case {
                label: "b",
                record: &b,
                paper: "paper B",
                guidance_aero: None,
            },
        ],
        &dir,
        &ComparisonOptions {
            size_px: (400, 300),
            ..ComparisonOptions::default()
        },
    )
    .unwrap();
    assert_eq!(w.files.len(), 6);
    assert_eq!(w.files[4].file_name().unwrap(), "cases_aero_loads.png");
    assert_eq!(w.files[5].file_name().unwrap(), "cases.md");
    assert_eq!(std::fs::read_to_string(&w.files[5]).unwrap(), table);
    assert!(table.contains("paper A") && table.contains("paper B"));
    for p in &w.files[..4] {
        assert!(check_png(p, (400, 300)) > 0.01);
    }
    // One 300 px panel per case; the model (blue, dashed) appears only for case a, in the
    // upper panel.
    assert!(check_png(&w.files[4], (400, 600)) > 0.01);
    let img = image::open(&w.files[4]).unwrap().to_rgb8();
    let blue = sil::report::plots::PALETTE[1];
    let blue_rows: Vec<u32> = img
        .enumerate_pixels()
        .filter(|(_, _, p)| p.0 == [blue.0, blue.1, blue.2])
        .map(|(_, y, _)| y)
        .collect();
    assert!(!blue_rows.is_empty());
    assert!(
        blue_rows.iter().all(|y| *y < 300),
        "model drawn in the second panel"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
