//! `hubsim`: the command line of hubsim, the software that stands in for wheels, tires and road
//! on a hub-coupled dynamometer test stand.
//!
//! Conventions of every subcommand: `--help`; `--json` prints machine-readable output on stdout
//! (snake_case keys with unit suffixes); errors go to stderr as one line, exit code 2 for bad
//! input.
#![allow(rustdoc::broken_intra_doc_links)] // doc comments double as --help text: "[N]" is a unit

mod commands;
mod measured;
mod plot;
mod scenario_file;
mod surfaces;
mod tire_file;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// hubsim — wheel, tire and road simulation for hub-coupled dynamometer test stands.
#[derive(Parser)]
#[command(name = "hubsim", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario (default: WLTC class 3b, reference vehicle, road) and write a time series,
    /// a summary and plots.
    Run(commands::run::RunArgs),
    /// Tire models: evaluate Fx, slip stiffness and peak, plot force–slip curves.
    #[command(subcommand)]
    Tire(commands::tire::TireCommand),
    /// Road surfaces and their friction.
    #[command(subcommand)]
    Surface(commands::surface::SurfaceCommand),
    /// Drive cycles: the built-in regulation cycles and user traces.
    #[command(subcommand)]
    Cycle(commands::cycle::CycleCommand),
    /// Coast-down (WLTP, D12).
    #[command(subcommand)]
    Coastdown(commands::coastdown::CoastdownCommand),
    /// The same scenario on several mountings (road, roller, hub), side by side.
    Compare(commands::compare::CompareArgs),
    /// Analyses over a scenario's cycle (slip loss against slip slope, parameter sensitivity).
    #[command(subcommand)]
    Analyze(commands::analyze::AnalyzeCommand),
    /// Identify radius, inertia, slip slope and tire temperature from measured logs.
    #[command(subcommand)]
    Identify(commands::identify::IdentifyCommand),
    /// Estimate the delay between two signals of a log (e.g. a CAN wheel speed against the
    /// dyno's) by cross-correlation.
    Align(commands::align::AlignArgs),
    /// Dyno load setting: iterate a stand's set coefficients until its coast-down matches the
    /// target road load (D13).
    Loadset(commands::loadset::LoadsetArgs),
}

fn main() -> ExitCode {
    // A panic is a bug in hubsim, never the user's fault: say so in one line, no backtrace.
    std::panic::set_hook(Box::new(|info| {
        eprintln!("internal error (a bug in hubsim, please report it): {info}");
    }));
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => commands::run::run(args),
        Command::Tire(cmd) => commands::tire::run(cmd),
        Command::Surface(cmd) => commands::surface::run(cmd),
        Command::Cycle(cmd) => commands::cycle::run(cmd),
        Command::Coastdown(cmd) => commands::coastdown::run(cmd),
        Command::Compare(args) => commands::compare::run(args),
        Command::Analyze(cmd) => commands::analyze::run(cmd),
        Command::Identify(cmd) => commands::identify::run(cmd),
        Command::Align(args) => commands::align::run(args),
        Command::Loadset(args) => commands::loadset::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let line = format!("{e:#}").replace('\n', " ");
            eprintln!("error: {line}");
            ExitCode::from(2)
        }
    }
}
