//! Flies one flight and writes its outputs with `sil::report`, for looking at the figures.
//!
//! `cargo run -p sil --release --example report_demo -- OUT_DIR [--short]`: the default
//! flight (paper initial state, constant aerodynamics) or a short one from 2 km; also
//! writes the comparison figures of the flight against itself with the guidance model off.
use fsw::guidance::scvx::Scvx;
use fsw::guidance::settings::GuidanceSettings;
use fsw::solver::ClarabelSolver;
use sil::flight::*;
use sil::report::*;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let out = std::path::PathBuf::from(args.get(1).map_or("report-demo", String::as_str));
    let short = args.iter().any(|a| a == "--short");
    let mut plant = plant::PlantConfig::default();
    plant.aero.mode = plant::AeroMode::Constant;
    if short {
        plant.initial.position_m = [2000.0, -150.0, 40.0];
        plant.initial.velocity_mps = [-200.0, 20.0, 0.0];
        plant.initial.mass_kg = 9000.0;
    }
    let mut fsw = fsw::cfg::FlightConfig::defaults();
    {
        use fsw::cfg::ids;
        fsw.set(ids::GUIDANCE_OBJECTIVE, 0, 1.0)?;
        fsw.set(ids::C_AERO_MODE, 0, 0.0)?;
        fsw.set(ids::GUIDANCE_MAX_ITERATIONS, 0, 40.0)?;
    }
    let guidance_aero = GuidanceAero::from_config(&fsw.guidance());
    let setup = FlightSetup {
        name: if short { "short" } else { "default" }.into(),
        plant,
        fsw,
        uplink: Default::default(),
        downlink: Default::default(),
        sim: SimConfig {
            capture: true,
            ..SimConfig::default()
        },
        criteria: SuccessCriteria::default(),
        target_velocity_mps: [-5.0, 0.0, 0.0],
        dry_mass_kg: 2750.0,
        database: None,
        forecast_error: Default::default(),
    };
    let rec = std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(move || {
            let planner = Scvx::new(GuidanceSettings::paper_default());
            fly(&setup, planner, ClarabelSolver::default())
        })?
        .join()
        .map_err(|_| anyhow::anyhow!("flight thread panicked"))??;
    let opts = ReportOptions {
        guidance_aero,
        ..ReportOptions::default()
    };
    let t0 = std::time::Instant::now();
    let w = write_outputs(&rec, &out, &opts)?;
    let t_write = t0.elapsed();
    let (c, table) = write_cases(
        &[
            Case {
                label: "flight",
                record: &rec,
                paper: "-",
                guidance_aero: opts.guidance_aero.as_ref(),
            },
            Case {
                label: "same flight, no model",
                record: &rec,
                paper: "-",
                guidance_aero: None,
            },
        ],
        &out,
        &ComparisonOptions {
            target_velocity_mps: [-5.0, 0.0, 0.0],
            ..ComparisonOptions::default()
        },
    )?;
    print!("{}", human_summary(&rec.summary));
    print!("{table}");
    for f in w.files.iter().chain(&c.files) {
        println!("wrote {}", f.display());
    }
    println!(
        "{} rows; write_outputs took {:.3} s",
        rec.rows.len(),
        t_write.as_secs_f64()
    );
    Ok(())
}
