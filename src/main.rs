//! `zupt`: command-line front end of the zupt toolkit.

#![forbid(unsafe_code)]

use zupt::{montecarlo, observability_cmd, run, simulate, tune};

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Foot-mounted inertial navigation with zero-velocity updates (Wagner, Kohl, Györfi 2022).
#[derive(Parser)]
#[command(name = "zupt", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the estimator over an IMU log and write its trajectory.
    Run(run::RunArgs),
    /// Classify the 15 error states as observable, unobservable or indistinguishable in a stance phase.
    Observability(observability_cmd::ObsArgs),
    /// List the paper's seven variants, one line each.
    Variants,
    /// List the input formats with their columns and units.
    Formats,
    /// Simulate a walk and its IMU (rapier3d foot, IMU error model) into a directory.
    Simulate(simulate::SimArgs),
    /// Monte Carlo comparison of the variants on simulated walks (the main job; defaults built in).
    Montecarlo(montecarlo::McArgs),
    /// Merge the partial results of `zupt montecarlo --shard` runs.
    Merge(montecarlo::MergeArgs),
    /// Choose the filter's noise values and the detector's margin on training walks with ground truth; write a TOML configuration.
    Tune(tune::TuneArgs),
}

fn main() -> ExitCode {
    // SIGINT, SIGTERM, SIGHUP: remove the partial outputs (an existing file is never touched
    // before its replacement is complete), then exit as interrupted.
    let _ = ctrlc::set_handler(|| {
        zupt::outdir::remove_partials();
        eprintln!("zupt: interrupted: partial outputs removed");
        std::process::exit(130);
    });
    let cli = Cli::parse();
    let res = match cli.command {
        Command::Run(a) => run::run(a),
        Command::Observability(a) => observability_cmd::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Montecarlo(a) => montecarlo::run(a),
        Command::Merge(a) => montecarlo::merge(a),
        Command::Tune(a) => tune::run(a),
        Command::Formats => zupt::stdout::print_text(
            &zupt_core::io::FORMATS
                .iter()
                .map(|(n, d)| format!("{n:<14} {d}\n"))
                .collect::<String>(),
        ),
        Command::Variants => zupt::stdout::print_text(
            &(zupt_core::config::VARIANTS
                .iter()
                .map(|(n, d)| format!("{n}  {d}\n"))
                .collect::<String>()
                + &format!(
                    "default (zupt run without --variant): No. 1 with the adaptive detector, the rolling-foot ZUPT (lever arm {} m), accelerometer noise {} m/s2 ({} m/s2 vertically) and each specific force rotated at its interval's mid-attitude\n",
                    zupt_core::config::ROLLING_LEVER_ARM_M,
                    zupt_core::config::RECOMMENDED_ACC_NOISE_M_S2,
                    zupt_core::config::RECOMMENDED_ACC_VERTICAL_NOISE_M_S2
                )),
        ),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("zupt: error: {e}");
            ExitCode::FAILURE
        }
    }
}
