//! The `tools` command: see `tools --help`.

use std::process::ExitCode;

use clap::Parser;

/// rlv data tools.
#[derive(Parser, Debug)]
#[command(
    name = "tools",
    version,
    about = "rlv data tools: aero database, geometry, gains, SOCP files"
)]
enum Cli {
    /// Build the aerodynamic database (modified Newtonian panels) or evaluate one point.
    Aerodb(tools::aero::cli::AerodbArgs),
    /// Read, summarise or write LaWGS wireframe geometry.
    Lawgs(tools::aero::cli::LawgsArgs),
    /// Plot an aerodynamic database CSV (C_D, C_L, x_CP versus alpha per Mach).
    Aeroplot(tools::aero::cli::AeroplotArgs),
    /// US Standard Atmosphere 1976 at one altitude: T, p, rho, a.
    Atmosphere(tools::atmosphere::AtmosphereArgs),
    /// Solve, compare and benchmark SOCPs (CBF files; embedded solver vs Clarabel).
    Socp(tools::socp::SocpArgs),
    /// Design the gain-scheduled pitch/yaw PID controllers (pole placement per slot) and
    /// report stability margins.
    Gains(tools::gains::GainsArgs),
    /// Count the instructions a flight target executed, per function and per guidance
    /// call, from a QEMU `-d in_asm,exec,nochain` log (see xtarget/profile.sh).
    TargetProfile(tools::target_profile::TargetProfileArgs),
}

fn main() -> ExitCode {
    let result = match Cli::parse() {
        Cli::Aerodb(a) => tools::aero::cli::aerodb(&a),
        Cli::Lawgs(a) => tools::aero::cli::lawgs_cmd(&a),
        Cli::Aeroplot(a) => tools::aero::cli::aeroplot(&a),
        Cli::Atmosphere(a) => tools::atmosphere::run(&a),
        Cli::Socp(a) => tools::socp::run(&a),
        Cli::Gains(a) => tools::gains::run(&a),
        Cli::TargetProfile(a) => tools::target_profile::run(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tools: error: {e:#}");
            ExitCode::from(2)
        }
    }
}
