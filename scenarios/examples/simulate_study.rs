//! Simulates a study into a dataset without the `comanip` command: the
//! library path (`Study` -> `trial_specs` -> `run_study`) in a dozen lines.
//! It links only the simulator crates, so it also builds in a fraction of
//! the command's time while working on the agent model.
//!
//! ```sh
//! cargo run --release -p scenarios --example simulate_study -- OUT_DIR [STUDY.toml] [TRIALS]
//! ```

use scenarios::{run_study, RunOptions, Study};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args
        .next()
        .ok_or("usage: simulate_study OUT_DIR [STUDY.toml] [TRIALS]")?;
    let study = match args.next() {
        Some(p) if p != "-" => Study::from_file(&p)?,
        _ => Study::default_study(),
    };
    let trials = args.next().map(|n| n.parse::<usize>()).transpose()?;
    let specs = study.trial_specs(trials);
    let options = RunOptions {
        jobs: std::thread::available_parallelism().map_or(1, usize::from),
        force: true,
        progress: false,
    };
    let summary = run_study(&study, &specs, out.as_ref(), &options)?;
    println!(
        "simulated {} trials ({} timed out) in {:.1} s into {out}",
        summary.manifest.trials.len(),
        summary.timed_out,
        summary.wall_time.as_secs_f64()
    );
    Ok(())
}
