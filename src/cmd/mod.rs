//! The subcommands.

use clap::{Parser, Subcommand};

pub mod evaluate;
pub mod features;
pub mod import;
pub mod merge;
pub mod plot_trial;
pub mod reproduce;
pub mod simulate;
pub mod stats;
pub mod stream;
pub mod sweep;
pub mod train;

/// Testbed for recognizing human intent in collaborative manipulation.
#[derive(Debug, Parser)]
#[command(name = "comanip", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate a study and write a dataset directory.
    Simulate(simulate::Args),
    /// Merge the shards of a `simulate --shard I/N` run into one dataset.
    Merge(merge::Args),
    /// Plot one trial's forces, velocities and power with its true intent.
    PlotTrial(plot_trial::Args),
    /// Import real recordings (CSV + mapping TOML) into a dataset directory.
    Import(import::Args),
    /// Train an intent recognizer on a dataset.
    Train(train::Args),
    /// Evaluate a trained recognizer on a dataset's test interactions.
    Evaluate(evaluate::Args),
    /// Export the sampled feature windows as CSV.
    Features(features::Args),
    /// Run the online recognizer on samples read from stdin.
    Stream(stream::Args),
    /// Reproduce the paper's tables and figures on the synthetic study.
    Reproduce(reproduce::Args),
    /// Sweep a study parameter and report recognizer F1 at each value.
    Sweep(sweep::Args),
    /// Fidelity report: how human the partners of a dataset are, per class.
    Stats(stats::Args),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Merge(a) => merge::run(a),
        Command::PlotTrial(a) => plot_trial::run(a),
        Command::Import(a) => import::run(a),
        Command::Train(a) => train::run(a),
        Command::Evaluate(a) => evaluate::run(a),
        Command::Features(a) => features::run(a),
        Command::Stream(a) => stream::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Stats(a) => stats::run(a),
    }
}
