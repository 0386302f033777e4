//! Monte-Carlo campaigns: seeding, jobs/shard independence, merge, CSV round trip, failure
//! recording, replay, and the success-rate campaigns (the last need the landing closed loop).
//!
//! The flights here are real closed-loop flights (SCvx + Clarabel through the bus) cut short
//! by `sim.t_max_s`, so they exercise the whole machinery in seconds.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use clap::Parser;
use sil::flight::FlightSetup;
use sil::mc::disperse::{self, DispersionConfig, Group};
use sil::mc::output::{self, CampaignData, CampaignFile};
use sil::mc::runner::{self, RunRow};
use sil::mc::{self, CampaignSpec, Shard};

/// Short flights: 3 s after arming.
const T_SHORT_S: f64 = 3.0;

fn short_base() -> FlightSetup {
    let mut b = mc::base::default_setup().unwrap();
    b.sim.t_max_s = T_SHORT_S;
    b
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("rlv-mc-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The file with every `wall_` column removed (CSV) or the `wall` object removed (JSON).
fn strip_wall_csv(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let h: Vec<String> = rd.headers().unwrap().iter().map(str::to_string).collect();
    let keep: Vec<usize> = (0..h.len())
        .filter(|&i| !h[i].starts_with("wall_"))
        .collect();
    let mut out = keep
        .iter()
        .map(|&i| h[i].clone())
        .collect::<Vec<_>>()
        .join(",")
        + "\n";
    for r in rd.records() {
        let r = r.unwrap();
        out += &(keep
            .iter()
            .map(|&i| r[i].to_string())
            .collect::<Vec<_>>()
            .join(",")
            + "\n");
    }
    out
}

fn strip_wall_json(path: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("wall");
    v
}

#[test]
fn run_seed_depends_on_the_pair_only_and_spreads() {
    let a: Vec<u64> = (0..1000).map(|k| mc::run_seed(7, k)).collect();
    let b: Vec<u64> = (0..1000).map(|k| mc::run_seed(7, k)).collect();
    assert_eq!(a, b);
    let mut s = a.clone();
    s.sort();
    s.dedup();
    assert_eq!(s.len(), 1000, "run seeds collide");
    assert_ne!(mc::run_seed(7, 0), mc::run_seed(8, 0));
    assert_ne!(mc::run_seed(0, 1), mc::run_seed(1, 0));
}

#[test]
fn dispersion_list_parsing() {
    assert_eq!(disperse::parse_list("aero").unwrap(), vec![Group::Aero]);
    assert_eq!(
        disperse::parse_list("cp, aero,cp").unwrap(),
        vec![Group::Aero, Group::Cp]
    );
    assert_eq!(disperse::parse_list("all").unwrap(), Group::ALL.to_vec());
    assert_eq!(disperse::parse_list("none").unwrap(), vec![]);
    let e = disperse::parse_list("aero,wnd").unwrap_err();
    assert!(e.contains("item 2 `wnd`"), "{e}");
}

#[test]
fn shard_parsing() {
    assert_eq!(Shard::parse("1/4").unwrap(), Shard { index: 1, count: 4 });
    assert!(Shard::parse("4/4").unwrap_err().contains("0..4"));
    assert!(Shard::parse("0/0").is_err());
    assert!(Shard::parse("x/2").is_err());
    assert!(Shard::parse("3").is_err());
    let s = Shard::parse("2/3").unwrap();
    assert_eq!(
        (0..9).filter(|k| s.contains(*k)).collect::<Vec<_>>(),
        vec![2, 5, 8]
    );
}

/// The planner's forecast is the run's own mean wind with the run's forecast error: the
/// power law sampled, scaled and turned (here 1.25 times, a quarter turn east -> north).
#[test]
fn the_forecast_carries_the_runs_forecast_error() {
    let mut setup = short_base();
    setup.plant.environment.wind = plant::environment::WindProfile::PowerLaw {
        ref_wind_mps: [0.0, 6.0, 0.0],
        ref_alt_m: 10.0,
        exponent: 1.0 / 7.0,
        max_alt_m: 10_000.0,
    };
    let exact = mc::runner::run_forecast(&setup).unwrap();
    setup.forecast_error = sil::flight::ForecastError {
        scale: 1.25,
        dir_deg: 90.0,
    };
    let wrong = mc::runner::run_forecast(&setup).unwrap();
    // Altitudes the forecast samples (10 m times powers of 2.5), and one above 10 km.
    for h in [10.0, 25.0, 156.25, 12_000.0] {
        let (w, _) = exact.at(h);
        let (f, _) = wrong.at(h);
        let truth = setup.plant.environment.wind.at(h);
        assert!(
            (w[1] - truth[1]).abs() < 1e-9 && w[2].abs() < 1e-12,
            "exact at {h}"
        );
        assert!(
            f[1].abs() < 1e-9 && (f[2] - 1.25 * w[1]).abs() < 1e-9,
            "error at {h}: {f:?}"
        );
    }
}

#[test]
fn draws_stay_in_their_ranges_and_streams_are_independent() {
    let base = short_base();
    let spec = CampaignSpec::new(200, 3, Group::ALL.to_vec(), "default", &base);
    let cfg = DispersionConfig::default();
    let cols = spec.columns();
    let mut cd = Vec::new();
    for k in 0..200 {
        let (s, seed, v) = spec.setup_for_run(&base, k);
        assert_eq!(v.len(), cols.len());
        assert_eq!(s.sim.seed, seed);
        s.plant.validate().unwrap();
        let at = |name: &str| v[cols.iter().position(|c| *c == name).unwrap()];
        let f = at("d_cd_factor");
        assert!((1.0 + cfg.cd_rel[0]..=1.0 + cfg.cd_rel[1]).contains(&f));
        assert!((0.9..=1.1).contains(&at("d_xcp_factor")));
        assert!(at("d_initial_mass_kg") <= 12_000.0 && at("d_initial_mass_kg") >= 11_760.0);
        assert!((0.0..=1e-6).contains(&at("d_up_ber")));
        assert!((0.0..=2.0).contains(&at("d_att_err_deg")));
        // Engine errors: bias and misalignment drawn in their ranges and set in the plant.
        let b = at("d_thrust_bias_rel");
        assert!((cfg.thrust_bias_rel[0]..=cfg.thrust_bias_rel[1]).contains(&b));
        assert_eq!(s.plant.engine.thrust_bias_rel, b);
        for (col, x) in [
            ("d_misalign_y_deg", s.plant.engine.misalign_y_deg),
            ("d_misalign_z_deg", s.plant.engine.misalign_z_deg),
        ] {
            assert!((cfg.misalign_deg[0]..=cfg.misalign_deg[1]).contains(&at(col)));
            assert_eq!(x, at(col));
        }
        assert_eq!(s.plant.aero.cd_factor, f);
        // Forecast error: drawn in its ranges and recorded in the setup the runner reads.
        let (fs, fd) = (at("d_forecast_scale"), at("d_forecast_dir_deg"));
        assert!((1.0 + cfg.forecast_scale_rel[0]..=1.0 + cfg.forecast_scale_rel[1]).contains(&fs));
        assert!((cfg.forecast_dir_deg[0]..=cfg.forecast_dir_deg[1]).contains(&fd));
        assert_eq!((s.forecast_error.scale, s.forecast_error.dir_deg), (fs, fd));
        cd.push(f);
        // The same run with only `aero` draws the same aero values.
        let only = CampaignSpec::new(200, 3, vec![Group::Aero], "default", &base);
        let (_, _, v1) = only.setup_for_run(&base, k);
        assert_eq!(v1[0], f);
    }
    // Uniform on [0.8, 1.2]: mean 1, sd 0.115; 200 draws: mean within 4 sigma of 1.
    let mean = cd.iter().sum::<f64>() / cd.len() as f64;
    assert!(
        (mean - 1.0).abs() < 4.0 * 0.1155 / (200f64).sqrt(),
        "mean {mean}"
    );
    assert!(cd.iter().any(|x| *x < 0.85) && cd.iter().any(|x| *x > 1.15));
    // A degenerate range still consumes its draw: the next column keeps its value.
    let mut fixed = CampaignSpec::new(1, 3, vec![Group::Aero], "default", &base);
    fixed.dispersions.cd_rel = [0.1, 0.1];
    let free = CampaignSpec::new(1, 3, vec![Group::Aero], "default", &base);
    let (_, _, a) = fixed.setup_for_run(&base, 0);
    let (_, _, b) = free.setup_for_run(&base, 0);
    assert_eq!(a[0], 1.1);
    assert_eq!(a[1], b[1]);
    // Attitude dispersion rotates the initial attitude by the drawn angle.
    let (s, _, v) =
        CampaignSpec::new(1, 9, vec![Group::Initial], "d", &base).setup_for_run(&base, 0);
    let q = s.plant.initial.q_bi.unwrap();
    let v0 = nalgebra::Vector3::from(s.plant.initial.velocity_mps);
    let q0 = plant::attitude::from_body_x_axis(&-v0).unwrap();
    let dot = (q[0] * q0[0] + q[1] * q0[1] + q[2] * q0[2] + q[3] * q0[3])
        .abs()
        .min(1.0);
    let angle_deg = 2.0 * dot.acos().to_degrees();
    assert!((angle_deg - v[6]).abs() < 1e-6, "{angle_deg} vs {}", v[6]);
}

fn campaign(
    spec: &CampaignSpec,
    base: &Arc<FlightSetup>,
    jobs: usize,
    shard: Shard,
) -> Vec<RunRow> {
    let r = runner::run(
        spec,
        base.clone(),
        runner::fly_scvx(),
        jobs,
        shard,
        None,
        &mut |_| {},
    );
    assert!(!r.interrupted);
    assert!(r.missing.is_empty());
    r.rows
}

fn write(
    dir: &Path,
    spec: &CampaignSpec,
    shard: Shard,
    rows: Vec<RunRow>,
    nominal: Option<RunRow>,
) {
    let data = CampaignData {
        file: CampaignFile {
            format: output::FORMAT.into(),
            spec: spec.clone(),
            shard,
            runs_done: rows.len() as u64,
            missing: vec![],
            interrupted: false,
        },
        rows,
        nominal,
    };
    let s = output::summarise(&data, 1.0, 1);
    output::write_dir(dir, &data, &s).unwrap();
}

#[test]
fn results_do_not_depend_on_jobs_or_shards_and_merge_equals_unsharded() {
    let base = Arc::new(short_base());
    let groups = disperse::parse_list("aero,cp,sensors,bus,initial").unwrap();
    let spec = CampaignSpec::new(5, 42, groups, "default", &base);
    let one = campaign(&spec, &base, 1, Shard::ALL);
    let two = campaign(&spec, &base, 2, Shard::ALL);
    let s0 = campaign(&spec, &base, 1, Shard { index: 0, count: 2 });
    let s1 = campaign(&spec, &base, 2, Shard { index: 1, count: 2 });
    assert_eq!(one.len(), 5);
    assert_eq!(
        s0.iter().map(|r| r.index).collect::<Vec<_>>(),
        vec![0, 2, 4]
    );
    assert_eq!(s1.iter().map(|r| r.index).collect::<Vec<_>>(), vec![1, 3]);
    for r in &one {
        assert_ne!(r.outcome, "error", "run {} failed: {}", r.index, r.reason);
        assert!(r.track.len() >= 3, "track of run {}", r.index);
        assert!(r.wall_s > 0.0);
    }
    for (a, b) in one.iter().zip(&two) {
        assert!(
            a.same_result(b),
            "1 job vs 2 jobs, run {}:\n{a:?}\n{b:?}",
            a.index
        );
    }
    // Different dispersions give different flights (the check above can fail).
    assert_ne!(one[0].final_r_m, one[1].final_r_m);

    let root = tmp("merge");
    let nominal = runner::run_nominal(&spec, &base, &*runner::fly_scvx());
    write(
        &root.join("full"),
        &spec,
        Shard::ALL,
        one.clone(),
        Some(nominal.clone()),
    );
    write(
        &root.join("s0"),
        &spec,
        Shard { index: 0, count: 2 },
        s0,
        Some(nominal),
    );
    write(
        &root.join("s1"),
        &spec,
        Shard { index: 1, count: 2 },
        s1,
        None,
    );
    let merged = output::merge(&[root.join("s1"), root.join("s0")]).unwrap();
    assert!(merged.file.missing.is_empty());
    for (a, b) in one.iter().zip(&merged.rows) {
        assert!(a.same_result(b), "unsharded vs merged, run {}", a.index);
    }
    let s = output::summarise(&merged, 2.0, 1);
    output::write_dir(&root.join("merged"), &merged, &s).unwrap();
    assert_eq!(
        strip_wall_csv(&root.join("full").join("runs.csv")),
        strip_wall_csv(&root.join("merged").join("runs.csv"))
    );
    for f in ["tracks.csv", "nominal_track.csv", "nominal.csv"] {
        assert_eq!(
            std::fs::read(root.join("full").join(f)).unwrap(),
            std::fs::read(root.join("merged").join(f)).unwrap(),
            "{f}"
        );
    }
    assert_eq!(
        strip_wall_json(&root.join("full/summary.json")),
        strip_wall_json(&root.join("merged/summary.json"))
    );
    // A shard of another campaign is refused, and so is a run twice.
    let other = CampaignSpec::new(5, 43, spec.groups.clone(), "default", &base);
    write(&root.join("other"), &other, Shard::ALL, vec![], None);
    let e = output::merge(&[root.join("s0"), root.join("other")]).unwrap_err();
    assert!(format!("{e}").contains("different campaign"), "{e}");
    let e = output::merge(&[root.join("s0"), root.join("full")]).unwrap_err();
    assert!(format!("{e}").contains("appears in both"), "{e}");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn failed_runs_are_recorded_with_their_reason_and_the_campaign_continues() {
    let base = Arc::new(short_base());
    let mut spec = CampaignSpec::new(6, 5, vec![Group::Mass], "default", &base);
    // Up to 20 % more than the full load: those draws are invalid plant configurations.
    spec.dispersions.initial_mass_rel = [-0.2, 0.2];
    spec.dispersions.dry_mass_rel = [0.0, 0.0];
    let rows = campaign(&spec, &base, 2, Shard::ALL);
    assert_eq!(rows.len(), 6);
    let mut errors = 0;
    for r in &rows {
        let too_heavy = r.dispersed[0] > base.plant.mass.full_mass_kg;
        if too_heavy {
            errors += 1;
            assert_eq!(r.outcome, "error");
            assert_eq!(r.failure, "error");
            assert!(r.reason.contains("initial.mass_kg"), "reason: {}", r.reason);
            assert!(r.landing_error_m.is_nan());
        } else {
            assert_ne!(r.outcome, "error", "run {}: {}", r.index, r.reason);
            assert_eq!(r.outcome, "timeout");
            assert_eq!(r.failure, "timeout");
            assert!(r.reason.contains("timeout at t = 3.0 s"), "{}", r.reason);
        }
    }
    assert!(
        errors > 0 && errors < 6,
        "{errors} errors: pick another seed"
    );
    let s = output::Summary::compute(&spec, &rows, 1.0, 2);
    assert_eq!(s.errors, errors);
    assert_eq!(s.failures_by_reason.get("error"), Some(&errors));
    assert_eq!(s.outcomes.get("timeout"), Some(&(6 - errors)));
    // Round trip through the files keeps NaNs and reasons.
    let dir = tmp("failures");
    write(&dir, &spec, Shard::ALL, rows.clone(), None);
    let back = output::read_dir(&dir).unwrap();
    for (a, b) in rows.iter().zip(&back.rows) {
        assert!(a.same_result(b));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn summary_statistics() {
    assert_eq!(output::wilson95(0, 0), [0.0, 1.0]);
    assert_eq!(output::wilson95(0, 100)[0], 0.0);
    // 0 of 100: upper bound z^2 / (n + z^2) = 3.70 %.
    assert!((output::wilson95(0, 100)[1] - 0.0370).abs() < 5e-4);
    // Wilson interval of 45/100: 0.3561..0.5475 (textbook value).
    let [lo, hi] = output::wilson95(45, 100);
    assert!(
        (lo - 0.3561).abs() < 5e-4 && (hi - 0.5475).abs() < 5e-4,
        "{lo} {hi}"
    );
    let [lo, hi] = output::wilson95(20, 20);
    assert!((lo - 0.8389).abs() < 5e-4 && hi == 1.0, "{lo} {hi}");
    let p = output::Percentiles::of((1..=100).map(f64::from).chain([f64::NAN]));
    assert_eq!(
        (p.n, p.p50, p.p95, p.p99, p.max),
        (100, 50.0, 95.0, 99.0, 100.0)
    );
}

#[test]
fn malformed_campaign_files_are_reported_with_their_place() {
    let base = short_base();
    let spec = CampaignSpec::new(2, 1, vec![Group::Cp], "default", &base);
    let dir = tmp("malformed");
    write(&dir, &spec, Shard::ALL, vec![], None);
    let runs = dir.join("runs.csv");
    let header = std::fs::read_to_string(&runs).unwrap();
    let cols = output::header(&spec).len();
    let mut fields = vec!["0".to_string(); cols];
    fields[2] = "1.0x".into();
    std::fs::write(&runs, format!("{header}{}\n", fields.join(","))).unwrap();
    let e = format!("{:#}", output::read_dir(&dir).unwrap_err());
    assert!(e.contains("line 2, column 3 (`d_xcp_factor`)"), "{e}");
    std::fs::write(&runs, "index,seed\n").unwrap();
    let e = format!("{:#}", output::read_dir(&dir).unwrap_err());
    assert!(e.contains("line 1") && e.contains("header"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
    let disp = tmp("disp");
    let toml_path = disp.join("d.toml");
    std::fs::write(&toml_path, "cd_rel = [0.2, -0.2]\n").unwrap();
    let e = format!(
        "{:#}",
        sil::mc::cli::read_dispersions(&toml_path).unwrap_err()
    );
    assert!(e.contains("cd_rel"), "{e}");
    std::fs::write(&toml_path, "cd_rell = [0.1, 0.2]\n").unwrap();
    let e = format!(
        "{:#}",
        sil::mc::cli::read_dispersions(&toml_path).unwrap_err()
    );
    assert!(e.contains("cd_rell") && e.contains("line 1"), "{e}");
    let _ = std::fs::remove_dir_all(&disp);
}

#[derive(Parser)]
enum Cli {
    Mc(sil::mc::cli::McArgs),
}

fn sil_mc(args: &[&str]) -> anyhow::Result<String> {
    let Cli::Mc(mc) = Cli::try_parse_from(["sil", "mc"].into_iter().chain(args.iter().copied()))?;
    let mut out = Vec::new();
    sil::mc::cli::run(mc, &mut out)?;
    Ok(String::from_utf8(out).unwrap())
}

#[test]
fn command_line_campaign_shards_merge_plots_and_replay() {
    let root = tmp("cli");
    let d = |n: &str| root.join(n).to_string_lossy().into_owned();
    let common = [
        "--runs",
        "3",
        "--disperse",
        "aero,wind,gust,turbulence",
        "--seed",
        "11",
        "--t-max-s",
        "3",
    ];
    let full = d("full");
    let mut a: Vec<&str> = common.to_vec();
    a.extend(["--jobs", "2", "--out", &full, "--json"]);
    let text = sil_mc(&a).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["runs"], 3);
    assert_eq!(
        v["disperse"],
        serde_json::json!(["aero", "wind", "gust", "turbulence"])
    );
    for png in [
        "trajectories.png",
        "landing.png",
        "landing_zoom.png",
        "hist_position_error.png",
        "hist_velocity_error.png",
        "success_vs_param.png",
        "miss_vs_param.png",
    ] {
        let bytes = std::fs::read(root.join("full").join(png)).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{png}");
    }
    let (s0, s1, merged) = (d("s0"), d("s1"), d("merged"));
    for (shard, out) in [("0/2", &s0), ("1/2", &s1)] {
        let mut a: Vec<&str> = common.to_vec();
        a.extend(["--jobs", "1", "--shard", shard, "--out", out, "--no-plots"]);
        sil_mc(&a).unwrap();
    }
    sil_mc(&["merge", &s0, &s1, "--out", &merged, "--no-plots"]).unwrap();
    assert_eq!(
        strip_wall_csv(&root.join("full/runs.csv")),
        strip_wall_csv(&root.join("merged/runs.csv"))
    );
    assert_eq!(
        strip_wall_json(&root.join("full/summary.json")),
        strip_wall_json(&root.join("merged/summary.json"))
    );
    let text = sil_mc(&["--replay", &full, "--run", "2"]).unwrap();
    assert!(text.contains("identical to its campaign row"), "{text}");
    assert!(root.join("full/replay-2/telemetry.csv").exists());
    // Tamper with the row: the replay notices.
    let runs = root.join("full/runs.csv");
    let t = std::fs::read_to_string(&runs).unwrap();
    let mut lines: Vec<String> = t.lines().map(str::to_string).collect();
    let mut rec: Vec<String> = lines[3].split(',').map(str::to_string).collect();
    rec[2] = "0.5".into();
    lines[3] = rec.join(",");
    std::fs::write(&runs, lines.join("\n") + "\n").unwrap();
    let e = format!(
        "{:#}",
        sil_mc(&["--replay", &full, "--run", "2"]).unwrap_err()
    );
    assert!(e.contains("d_cd_factor"), "{e}");
    // Argument errors.
    assert!(
        sil_mc(&["--disperse", "aerox"])
            .unwrap_err()
            .to_string()
            .contains("aerox")
    );
    assert!(
        sil_mc(&["--shard", "2/2"])
            .unwrap_err()
            .to_string()
            .contains("0..2")
    );
    let _ = std::fs::remove_dir_all(&root);
}

/// The acceptance test: a 20-run `aero` campaign on the default scenario reaches at
/// least 95 % success. Full flights (about 30 s in release on 2 cores; the README's test
/// command is a release build).
#[test]
fn aero_campaign_of_twenty_runs_succeeds_at_least_95_percent() {
    let base = Arc::new(mc::base::default_setup().unwrap());
    let spec = CampaignSpec::new(20, 1, vec![Group::Aero], "default", &base);
    let rows = campaign(&spec, &base, 2, Shard::ALL);
    let s = output::Summary::compute(&spec, &rows, 1.0, 2);
    eprintln!("{}", s.human());
    assert!(s.success_rate >= 0.95, "success rate {}", s.success_rate);
}

/// The paper-mode campaign runs and its rates are recorded (printed for the report).
#[test]
fn paper_mode_aero_campaign_runs_and_reports_its_rate() {
    let base = Arc::new(mc::base::paper_setup().unwrap());
    let spec = CampaignSpec::new(20, 1, vec![Group::Aero], "paper", &base);
    let rows = campaign(&spec, &base, 2, Shard::ALL);
    assert_eq!(rows.len(), 20);
    assert!(rows.iter().all(|r| r.outcome != "error"), "harness errors");
    let s = output::Summary::compute(&spec, &rows, 1.0, 2);
    eprintln!("{}", s.human());
    assert!((0.0..=1.0).contains(&s.recovery_rate));
}

#[test]
fn a_stopped_campaign_keeps_the_runs_that_finished() {
    use std::sync::atomic::{AtomicBool, Ordering};
    let base = Arc::new(short_base());
    let spec = CampaignSpec::new(6, 2, vec![Group::Cp], "default", &base);
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    // Ctrl-C as soon as the first run has finished.
    let r = runner::run(
        &spec,
        base,
        runner::fly_scvx(),
        1,
        Shard::ALL,
        Some(stop),
        &mut |_| flag.store(true, Ordering::SeqCst),
    );
    assert!(r.interrupted);
    assert!(
        !r.rows.is_empty() && r.rows.len() < 6,
        "{} rows",
        r.rows.len()
    );
    assert_eq!(r.rows.len() + r.missing.len(), 6);
    assert_eq!(r.rows[0].index, 0);
    assert!(r.missing.contains(&5));
}

/// A scenario file equal to the built-in scenario (some keys spelled out with their default
/// values, and a `[dispersions]` table with the default ranges) gives the same rows as the
/// built-in base; its `[dispersions]` table and `--set` change the ranges; replay works.
#[test]
fn a_scenario_file_base_flies_the_same_runs_as_the_built_in_base() {
    let root = tmp("scenario");
    let file = root.join("builtin.toml");
    std::fs::write(
        &file,
        "name = \"paper-nominal\"\n\
         [initial]\n\
         position_m = [25000.0, -20000.0, 0.0]\n\
         velocity_mps = [-850.0, 1200.0, 0.0]\n\
         mass_kg = 12000.0\n\
         [sim]\n\
         seed = 1\n\
         [dispersions]\n\
         cd_rel = [-0.2, 0.2]\n\
         thrust_bias_rel = [-0.02, 0.02]\n",
    )
    .unwrap();
    let d = |n: &str| root.join(n).to_string_lossy().into_owned();
    let f = file.to_string_lossy().into_owned();
    let common = [
        "--runs",
        "2",
        "--disperse",
        "aero,engine",
        "--seed",
        "5",
        "--t-max-s",
        "3",
        "--jobs",
        "2",
        "--no-plots",
        "--no-nominal",
    ];
    let (builtin, from_file, narrowed) = (d("builtin"), d("file"), d("narrowed"));
    let run = |extra: &[&str], out: &str| {
        let mut a: Vec<&str> = common.to_vec();
        a.extend(extra);
        a.extend(["--out", out]);
        sil_mc(&a).unwrap()
    };
    run(&[], &builtin);
    run(&["--scenario", &f], &from_file);
    assert_eq!(
        strip_wall_csv(&root.join("builtin/runs.csv")),
        strip_wall_csv(&root.join("file/runs.csv"))
    );
    let text = sil_mc(&["--replay", &from_file, "--run", "1"]).unwrap();
    assert!(text.contains("identical to its campaign row"), "{text}");
    // The file's ranges and `--set` are the campaign's ranges.
    std::fs::write(
        &file,
        "[dispersions]\ncd_rel = [-0.05, 0.05]\nmisalign_deg = [0.1, 0.2]\n",
    )
    .unwrap();
    run(
        &["--scenario", &f, "--set", "dispersions.cl_rel=[0.0, 0.01]"],
        &narrowed,
    );
    let data = output::read_dir(Path::new(&narrowed)).unwrap();
    assert_eq!(data.file.spec.dispersions.cd_rel, [-0.05, 0.05]);
    assert_eq!(data.file.spec.dispersions.cl_rel, [0.0, 0.01]);
    let cols = data.file.spec.columns();
    for r in &data.rows {
        let at = |name: &str| r.dispersed[cols.iter().position(|c| *c == name).unwrap()];
        assert!((0.95..=1.05).contains(&at("d_cd_factor")));
        assert!((1.0..=1.01).contains(&at("d_cl_factor")));
        assert!((0.1..=0.2).contains(&at("d_misalign_y_deg")));
        assert!((0.1..=0.2).contains(&at("d_misalign_z_deg")));
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn bad_dispersions_in_a_scenario_are_refused_with_key_and_line() {
    let root = tmp("scenario-bad");
    let file = root.join("bad.toml");
    let f = file.to_string_lossy().into_owned();
    let out = root.join("out").to_string_lossy().into_owned();
    let refuse = |text: &str| {
        std::fs::write(&file, text).unwrap();
        format!(
            "{:#}",
            sil_mc(&["--runs", "1", "--scenario", &f, "--out", &out]).unwrap_err()
        )
    };
    let e = refuse("name = \"x\"\n[dispersions]\ncd_rel = [-0.1, 0.1]\ncd_rell = [-0.1, 0.1]\n");
    assert!(e.contains("cd_rell") && e.contains("bad.toml:4"), "{e}");
    let e = refuse("[dispersions]\n\nxcp_rel = [0.1, -0.1]\n");
    assert!(
        e.contains("dispersions.xcp_rel") && e.contains(":3") && e.contains("exceeds"),
        "{e}"
    );
    let e = refuse("[dispersions]\ndrop_prob = [0.0, 1.5]\n");
    assert!(
        e.contains("dispersions.drop_prob") && e.contains("physically valid"),
        "{e}"
    );
    let e = refuse("[dispersions]\ncd_rel = [-1.5, 0.2]\n");
    assert!(e.contains("dispersions.cd_rel"), "{e}");
    let e = refuse("[dispersions]\nthrust_bias_rel = [-0.02, 0.9]\n");
    assert!(e.contains("dispersions.thrust_bias_rel"), "{e}");
    // A --set override is checked the same way.
    std::fs::write(&file, "").unwrap();
    let e = format!(
        "{:#}",
        sil_mc(&[
            "--runs",
            "1",
            "--scenario",
            &f,
            "--set",
            "dispersions.ber=[0.5, 0.1]",
            "--out",
            &out
        ])
        .unwrap_err()
    );
    assert!(e.contains("dispersions.ber"), "{e}");
    let _ = std::fs::remove_dir_all(&root);
}

/// Ctrl-C on the real command: SIGINT stops the campaign between runs, the finished runs are
/// written, `campaign.json` lists the rest as missing, and the exit status is 2.
#[test]
fn sigint_keeps_the_finished_runs_and_exits_with_status_2() {
    let root = tmp("sigint");
    let out = root.join("out");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_sil"))
        .args(["mc", "--runs", "2000", "--disperse", "cp", "--seed", "3"])
        .args([
            "--t-max-s",
            "1",
            "--jobs",
            "1",
            "--no-plots",
            "--no-nominal",
        ])
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // The output directory appears once the handler is installed and the runs start; a
    // few runs (about 0.2-0.5 s each) finish before the signal. That some are kept is
    // asserted deterministically by `a_stopped_campaign_keeps_the_runs_that_finished`.
    while !out.exists() {
        assert!(child.try_wait().unwrap().is_none(), "sil mc ended early");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(2000));
    let killed = std::process::Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let result = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    let data = output::read_dir(&out).unwrap();
    assert!(data.file.interrupted);
    assert_eq!(data.rows.len() as u64, data.file.runs_done);
    assert_eq!(data.rows.len() + data.file.missing.len(), 2000);
    assert!(data.rows.len() < 2000, "{} rows", data.rows.len());
    eprintln!("{} runs kept before SIGINT", data.rows.len());
    // The kept runs are the first ones (one job flies them in order), and complete.
    for (k, r) in data.rows.iter().enumerate() {
        assert_eq!(r.index, k as u64);
        assert_ne!(r.outcome, "error", "{}", r.reason);
    }
    let _ = std::fs::remove_dir_all(&root);
}

/// A flight that never gets a guidance plan (1.5 km up, falling at 300 m/s: no trajectory
/// exists) is classed `crashed:no_plan`, with the reason saying the engine never ignited.
#[test]
fn a_crash_without_any_plan_is_classed_no_plan() {
    let root = tmp("noplan");
    let out = root.join("out").to_string_lossy().into_owned();
    sil_mc(&[
        "--runs",
        "1",
        "--disperse",
        "none",
        "--set",
        "initial.position_m=[1500,0,0]",
        "--set",
        "initial.velocity_mps=[-300,0,0]",
        "--no-plots",
        "--no-nominal",
        "--out",
        &out,
    ])
    .unwrap();
    let data = output::read_dir(Path::new(&out)).unwrap();
    let r = &data.rows[0];
    assert_eq!(r.outcome, "crashed");
    assert_eq!(r.guidance_solves, 0);
    assert_eq!(r.failure, "crashed:no_plan", "{}", r.reason);
    assert!(
        r.reason.contains("never ignited") && r.reason.contains("speed error"),
        "{}",
        r.reason
    );
    assert_eq!(r.propellant_used_kg, 0.0);
    let s = output::Summary::compute(&data.file.spec, &data.rows, 1.0, 1);
    assert_eq!(s.failures_by_reason.get("crashed:no_plan"), Some(&1));
    let _ = std::fs::remove_dir_all(&root);
}
