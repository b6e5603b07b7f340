//! `comanip`: the command-line front of the testbed. A thin binary over the
//! library crates (`scenarios`, `sim`, `agents`, `recording`, `recognizer`,
//! `classifiers`, `fidelity`): each subcommand lives in `cmd/<name>.rs`, parses its
//! arguments with clap and calls the libraries; errors are reported once, as
//! one clear message, with a non-zero exit code.

mod cmd;

use clap::Parser;
use std::process::ExitCode;

/// Exit code of a run ended by SIGINT or SIGTERM (128 + SIGINT's 2, as a
/// shell reports a Ctrl-C).
const INTERRUPTED: i32 = 130;

fn main() -> ExitCode {
    // Destructors do not run when a signal ends the process: on SIGINT or
    // SIGTERM remove the temporary files and folders being written (a
    // `simulate --out X` writes into `X.tmp-<pid>`), then exit.
    let handler = ctrlc::set_handler(|| {
        let left = dataset::atomic::remove_registered();
        for p in left {
            eprintln!("error: could not remove the temporary {}", p.display());
        }
        eprintln!("interrupted");
        std::process::exit(INTERRUPTED);
    });
    if let Err(e) = handler {
        eprintln!("warning: no SIGINT/SIGTERM handler ({e}); an interrupted run may leave temporary files");
    }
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
