//! Flight outputs: the files `sil fly` writes and the comparison figures of `sil cases`.
//!
//! [`write_outputs`] turns one [`FlightRecord`] into a directory:
//!
//! | file | content |
//! | --- | --- |
//! | `summary.json` | the [`FlightSummary`], pretty-printed, keys in declaration order |
//! | `telemetry.csv` | one row per record (10 Hz): truth, plant diagnostics, telemetry ([`csv`]) |
//! | `events.csv` | events as the ground received them |
//! | `uplink.bin`, `downlink.bin` | raw bus captures, only when captured |
//! | `trajectory.png`, `states.png`, `propulsion.png`, `attitude.png`, `aero_loads.png` | figures ([`plots`]) |
//!
//! [`write_comparison`] overlays several flights like the paper's Fig. 8 and Fig. 10,
//! [`write_cases`] adds `cases.md`, and
//! [`comparison_table`] prints their results beside the paper's. [`human_summary`] is the
//! few lines a user reads on the terminal.
//!
//! Determinism: every byte of `summary.json` except the `timing` object, and every byte of
//! `telemetry.csv` and `events.csv`, depends only on the record (floats are written with
//! Rust's shortest round-trip formatting); two identical runs give identical files. The
//! full column list and units are in `docs/outputs.md`.
//!
//! ```no_run
//! # fn demo(record: &sil::flight::FlightRecord) -> Result<(), sil::report::ReportError> {
//! use sil::report::{ReportOptions, human_summary, write_outputs};
//! let written = write_outputs(record, std::path::Path::new("out"), &ReportOptions::default())?;
//! eprintln!("{}", human_summary(&record.summary));
//! for f in &written.files {
//!     eprintln!("wrote {}", f.display());
//! }
//! # Ok(()) }
//! ```

pub mod csv;
pub mod font;
pub mod plots;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use fsw::guidance::{CAeroMode, CdTable, DragModel, GuidanceSettings};

use crate::flight::{FlightRecord, FlightSummary, Row};

/// Errors of the report writers; each names the file concerned.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file or directory could not be created or written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error("cannot draw {}: {message}", path.display())]
    Plot {
        /// The figure file.
        path: PathBuf,
        /// The cause.
        message: String,
    },
    /// The summary could not be serialised.
    #[error("cannot serialise the summary for {}: {source}", path.display())]
    Json {
        /// The summary file.
        path: PathBuf,
        /// The cause.
        source: serde_json::Error,
    },
    /// The input cannot be reported (e.g. no flights to compare).
    #[error("nothing to report: {0}")]
    Empty(String),
    /// An option is out of range.
    #[error("invalid report option `{field}`: {message}")]
    InvalidOption {
        /// The option's name.
        field: &'static str,
        /// What is wrong with it.
        message: String,
    },
}

/// The drag coefficient `c_aero` the guidance assumed, to redraw its aerodynamic load model.
#[derive(Clone)]
pub enum CAero {
    /// A guidance drag model evaluated at each row's Mach number (fixed or Mach-switched).
    Model(DragModel),
    /// The adapted case (the paper's Tab. 7): `C_D(M)` at 180 deg from the planner's table,
    /// evaluated at each row's Mach number (0 where the table is empty).
    Adapted(Box<CdTable>),
    /// Any other rule, given the row (e.g. the adapted case's `C_D(M)` at 180 deg).
    Callback(Arc<dyn Fn(&Row) -> f64 + Send + Sync>),
}

impl core::fmt::Debug for CAero {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            CAero::Model(m) => f.debug_tuple("Model").field(m).finish(),
            CAero::Adapted(t) => f.debug_tuple("Adapted").field(t).finish(),
            CAero::Callback(_) => f.write_str("Callback(..)"),
        }
    }
}

/// The guidance's spherical drag model: `|D| = 1/2 rho |v|^2 S c_aero` (the paper's Eq. 22
/// magnitude), drawn beside the plant's aerodynamic force (the paper's Fig. 9).
#[derive(Clone, Debug)]
pub struct GuidanceAero {
    /// Drag reference area `S_a`, m^2.
    pub s_ref_m2: f64,
    /// The drag coefficient.
    pub c_aero: CAero,
}

impl GuidanceAero {
    /// The model a flight configuration selects for modes 0 (fixed) and 1 (Mach-switched,
    /// with the planner's smoothing width); `None` for mode 2 (adapted), whose `C_D` table
    /// is the planner's: pass a [`CAero::Callback`] for it.
    pub fn from_config(c: &fsw::cfg::GuidanceConfig) -> Option<Self> {
        let model = match c.c_aero_mode {
            0 => DragModel::Constant(c.c_aero_fixed),
            1 => DragModel::MachSwitched {
                supersonic: c.c_aero_supersonic,
                subsonic: c.c_aero_subsonic,
                width: fsw::guidance::bind::MACH_SWITCH_WIDTH,
            },
            _ => return None,
        };
        Some(Self {
            s_ref_m2: c.ref_area_m2,
            c_aero: CAero::Model(model),
        })
    }

    /// The model of planner settings (as bound from the configuration by
    /// `fsw::guidance::bind::settings_from_config`), for every `c_aero` mode.
    pub fn from_settings(s: &GuidanceSettings) -> Self {
        let c_aero = match s.c_aero {
            CAeroMode::Fixed(c) => CAero::Model(DragModel::Constant(c)),
            CAeroMode::MachSwitched {
                supersonic,
                subsonic,
                width,
            } => CAero::Model(DragModel::MachSwitched {
                supersonic,
                subsonic,
                width,
            }),
            CAeroMode::Adapted => CAero::Adapted(Box::new(s.cd_table)),
        };
        Self {
            s_ref_m2: s.s_ref_m2,
            c_aero,
        }
    }

    /// `c_aero` at `row`.
    pub fn coefficient(&self, row: &Row) -> f64 {
        match &self.c_aero {
            CAero::Model(m) => m.coefficient(row.diag.mach).0,
            CAero::Adapted(t) => t.eval(row.diag.mach).unwrap_or(0.0),
            CAero::Callback(f) => f(row),
        }
    }

    /// The modelled drag magnitude at `row`, N, from the row's air density and airspeed.
    pub fn force_n(&self, row: &Row) -> f64 {
        let v = row.diag.airspeed_mps;
        0.5 * row.diag.atmosphere.density_kgpm3 * v * v * self.s_ref_m2 * self.coefficient(row)
    }
}

/// What [`write_outputs`] writes.
#[derive(Clone, Debug)]
pub struct ReportOptions {
    /// Draw the PNG figures (the CSV and JSON files are always written).
    pub plots: bool,
    /// The guidance's drag model for `aero_loads.png`; without it the figure shows the
    /// plant's force only.
    pub guidance_aero: Option<GuidanceAero>,
    /// Figure size, px (width, height); each figure lays out its panels inside it.
    pub size_px: (u32, u32),
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            plots: true,
            guidance_aero: None,
            size_px: (1400, 900),
        }
    }
}

impl ReportOptions {
    fn validate(&self) -> Result<(), ReportError> {
        let (w, h) = self.size_px;
        if !(200..=8000).contains(&w) || !(200..=8000).contains(&h) {
            return Err(ReportError::InvalidOption {
                field: "size_px",
                message: format!("{w} x {h} px is outside 200..=8000 px per side"),
            });
        }
        if let Some(g) = &self.guidance_aero {
            if !(g.s_ref_m2.is_finite() && g.s_ref_m2 > 0.0) {
                return Err(ReportError::InvalidOption {
                    field: "guidance_aero.s_ref_m2",
                    message: format!("{} m^2 is not a positive area", g.s_ref_m2),
                });
            }
        }
        Ok(())
    }
}

/// The files a writer produced, in the order written.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Written {
    /// Paths of the files.
    pub files: Vec<PathBuf>,
}

fn write_file(path: PathBuf, bytes: &[u8], out: &mut Written) -> Result<(), ReportError> {
    std::fs::write(&path, bytes).map_err(|source| ReportError::Io {
        path: path.clone(),
        source,
    })?;
    out.files.push(path);
    Ok(())
}

fn create_dir(dir: &Path) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Io {
        path: dir.to_path_buf(),
        source,
    })
}

/// `summary` as pretty-printed JSON (keys in declaration order, a final newline).
pub fn summary_json(summary: &FlightSummary) -> Result<String, serde_json::Error> {
    let mut s = serde_json::to_string_pretty(summary)?;
    s.push('\n');
    Ok(s)
}

/// Writes every output of one flight into `dir` (created if needed).
pub fn write_outputs(
    record: &FlightRecord,
    dir: &Path,
    opts: &ReportOptions,
) -> Result<Written, ReportError> {
    opts.validate()?;
    create_dir(dir)?;
    let mut out = Written::default();
    let path = dir.join("summary.json");
    let json = summary_json(&record.summary).map_err(|source| ReportError::Json {
        path: path.clone(),
        source,
    })?;
    write_file(path, json.as_bytes(), &mut out)?;
    write_file(
        dir.join("telemetry.csv"),
        csv::telemetry_csv(&record.rows).as_bytes(),
        &mut out,
    )?;
    write_file(
        dir.join("events.csv"),
        csv::events_csv(&record.events).as_bytes(),
        &mut out,
    )?;
    if !record.capture_up.is_empty() {
        write_file(dir.join("uplink.bin"), &record.capture_up, &mut out)?;
    }
    if !record.capture_down.is_empty() {
        write_file(dir.join("downlink.bin"), &record.capture_down, &mut out)?;
    }
    if opts.plots {
        plots::flight_plots(record, dir, opts, &mut out)?;
    }
    Ok(out)
}

/// A few lines for the terminal: outcome, landing error, touchdown velocity, final mass,
/// flight time, guidance solves and failures, real-time factor.
pub fn human_summary(s: &FlightSummary) -> String {
    let mut t = String::new();
    let outcome = serde_json::to_value(s.outcome)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_else(|| format!("{:?}", s.outcome));
    let verdict = if s.success {
        "success"
    } else if s.recovered {
        "not a success (inside the recovery circle)"
    } else {
        "not a success"
    };
    let _ = writeln!(t, "{}: {outcome}, {verdict}", s.scenario);
    if let Some(r) = &s.refusal {
        let _ = writeln!(t, "  refused: {r}");
    }
    let v = s.touchdown_velocity_mps;
    let _ = writeln!(
        t,
        "  landing error {:.2} m, touchdown velocity [{:.2}, {:.2}, {:.2}] m/s (error {:.2} m/s)",
        s.landing_error_m, v[0], v[1], v[2], s.touchdown_speed_error_mps
    );
    let _ = writeln!(
        t,
        "  tilt {:.2} deg, rate {:.2} deg/s, final mass {:.1} kg ({:.1} kg propellant used)",
        s.tilt_deg, s.angular_rate_dps, s.final_mass_kg, s.propellant_used_kg
    );
    let _ = writeln!(
        t,
        "  flight time {:.2} s, max dynamic pressure {:.0} Pa, final mode {}{}",
        s.flight_time_s,
        s.max_dynamic_pressure_pa,
        s.final_mode,
        if s.safe_time_s > 0.0 {
            format!(", {:.2} s in Safe", s.safe_time_s)
        } else {
            String::new()
        }
    );
    let _ = writeln!(
        t,
        "  guidance {} solves, {} failures, {:.1} iterations per call; bus {} frames up, {} down, {} CRC errors, {} dropped",
        s.guidance.solves,
        s.guidance.failures,
        s.guidance.mean_iterations,
        s.bus.frames_up,
        s.bus.frames_down,
        s.bus.crc_errors,
        s.bus.dropped
    );
    if !s.faults_raised.is_empty() {
        let codes: Vec<String> = s
            .faults_raised
            .iter()
            .map(|&c| match fsw::mode::Fault::from_code(c) {
                Some(f) => format!("{f:?} (code {c})"),
                None => format!("unknown (code {c})"),
            })
            .collect();
        let _ = writeln!(t, "  faults raised: {}", codes.join(", "));
    }
    let _ = writeln!(
        t,
        "  real-time factor {:.1} (wall {:.2} s, {} conic solves, mean {:.2} ms, max {:.2} ms)",
        s.timing.real_time_factor,
        s.timing.wall_s,
        s.timing.socp_solves,
        s.timing.mean_socp_ms,
        s.timing.max_socp_ms
    );
    t
}

/// Options of [`write_comparison`].
#[derive(Clone, Debug)]
pub struct ComparisonOptions {
    /// Target velocity for the velocity error, inertial, m/s.
    pub target_velocity_mps: [f64; 3],
    /// Target (pad) position for the position error, inertial, m.
    pub target_position_m: [f64; 3],
    /// Figure size, px.
    pub size_px: (u32, u32),
}

impl Default for ComparisonOptions {
    fn default() -> Self {
        Self {
            target_velocity_mps: [0.0; 3],
            target_position_m: [0.0; 3],
            size_px: (1200, 800),
        }
    }
}

/// Writes the comparison figures of several flights into `dir`:
/// `cases_trajectory.png` (downrange vs altitude), `cases_position_error.png` (|r - r_pad|),
/// `cases_velocity_error.png` (|v - v_target|) and `cases_mass.png`, all versus time.
pub fn write_comparison(
    cases: &[(&str, &FlightRecord)],
    dir: &Path,
    opts: &ComparisonOptions,
) -> Result<Written, ReportError> {
    if cases.is_empty() {
        return Err(ReportError::Empty("no flights to compare".into()));
    }
    if cases.iter().all(|(_, r)| r.rows.is_empty()) {
        return Err(ReportError::Empty(
            "none of the flights has telemetry rows".into(),
        ));
    }
    ReportOptions {
        size_px: opts.size_px,
        ..ReportOptions::default()
    }
    .validate()?;
    create_dir(dir)?;
    let mut out = Written::default();
    plots::comparison_plots(cases, dir, opts, &mut out)?;
    Ok(out)
}

/// One line of [`comparison_table`].
#[derive(Clone, Copy, Debug)]
pub struct CaseLine<'a> {
    /// Case name.
    pub label: &'a str,
    /// The flight's summary.
    pub summary: &'a FlightSummary,
    /// What the paper reports for this case (free text, e.g. "recovered, ~0 m, ~50 m/s").
    pub paper: &'a str,
}

/// A Markdown table (also readable as plain text) of landing error, touchdown velocity,
/// final mass and success for each case, beside the paper's result.
pub fn comparison_table(lines: &[CaseLine<'_>]) -> String {
    let header = [
        "case",
        "outcome",
        "success",
        "recovered",
        "landing error [m]",
        "touchdown v [m/s]",
        "speed error [m/s]",
        "final mass [kg]",
        "flight time [s]",
        "paper result",
    ];
    let mut cells: Vec<Vec<String>> = vec![header.iter().map(|s| (*s).to_string()).collect()];
    for l in lines {
        let s = l.summary;
        let v = s.touchdown_velocity_mps;
        let outcome = serde_json::to_value(s.outcome)
            .ok()
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default();
        cells.push(vec![
            l.label.replace('|', "/"),
            outcome,
            if s.success { "yes" } else { "no" }.into(),
            if s.recovered { "yes" } else { "no" }.into(),
            format!("{:.2}", s.landing_error_m),
            format!("[{:.2}, {:.2}, {:.2}]", v[0], v[1], v[2]),
            format!("{:.2}", s.touchdown_speed_error_mps),
            format!("{:.1}", s.final_mass_kg),
            format!("{:.2}", s.flight_time_s),
            l.paper.replace('|', "/"),
        ]);
    }
    let ncol = header.len();
    let widths: Vec<usize> = (0..ncol)
        .map(|c| {
            cells
                .iter()
                .map(|r| r.get(c).map_or(0, |s| s.chars().count()))
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut t = String::new();
    for (i, r) in cells.iter().enumerate() {
        t.push('|');
        for (c, w) in widths.iter().enumerate() {
            let s = r.get(c).map_or("", String::as_str);
            // Numbers right-aligned, text left-aligned.
            let numeric = (4..=8).contains(&c) && i > 0;
            if numeric {
                let _ = write!(t, " {s:>w$} |");
            } else {
                let _ = write!(t, " {s:<w$} |");
            }
        }
        t.push('\n');
        if i == 0 {
            t.push('|');
            for (c, w) in widths.iter().enumerate() {
                let dashes = "-".repeat(*w);
                if (4..=8).contains(&c) {
                    let _ = write!(t, " {}: |", &dashes[1..]);
                } else {
                    let _ = write!(t, " {dashes} |");
                }
            }
            t.push('\n');
        }
    }
    t
}

/// One simulation case for [`write_cases`].
#[derive(Clone, Copy, Debug)]
pub struct Case<'a> {
    /// Case name (legend and table).
    pub label: &'a str,
    /// The flight.
    pub record: &'a FlightRecord,
    /// The paper's result for this case (free text for the table).
    pub paper: &'a str,
    /// The guidance's drag model of this case, for `cases_aero_loads.png`.
    pub guidance_aero: Option<&'a GuidanceAero>,
}

/// Everything `sil cases` writes into `dir`: the four comparison figures of
/// [`write_comparison`], `cases_aero_loads.png` (the paper's Fig. 9: one panel per case, the
/// plant's aerodynamic force beside the case's guidance model when given) and `cases.md`,
/// the [`comparison_table`]. Returns the files and the table text (for the terminal).
pub fn write_cases(
    cases: &[Case<'_>],
    dir: &Path,
    opts: &ComparisonOptions,
) -> Result<(Written, String), ReportError> {
    let pairs: Vec<(&str, &FlightRecord)> = cases.iter().map(|c| (c.label, c.record)).collect();
    let mut out = write_comparison(&pairs, dir, opts)?;
    let aero: Vec<(&str, &FlightRecord, Option<&GuidanceAero>)> = cases
        .iter()
        .map(|c| (c.label, c.record, c.guidance_aero))
        .collect();
    plots::aero_comparison_plot(&aero, dir, opts.size_px, &mut out)?;
    let lines: Vec<CaseLine<'_>> = cases
        .iter()
        .map(|c| CaseLine {
            label: c.label,
            summary: &c.record.summary,
            paper: c.paper,
        })
        .collect();
    let table = comparison_table(&lines);
    write_file(dir.join("cases.md"), table.as_bytes(), &mut out)?;
    Ok((out, table))
}
