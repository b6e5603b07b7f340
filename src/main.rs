//! `comanip`: the command-line front of the testbed. A thin binary over the
//! library crates (`scenarios`, `sim`, `agents`, `recording`, `recognizer`,
//! `classifiers`, `fidelity`): each subcommand lives in `cmd/<name>.rs`, parses its
//! arguments with clap and calls the libraries; errors are reported once, as
//! one clear message, with a non-zero exit code.

mod cmd;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cmd::Cli::parse();
    match cmd::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader went away (`comanip stream ... | head`): not an error.
        Err(e)
            if e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            }) =>
        {
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
