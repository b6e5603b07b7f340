//! `comanip closed-loop`: the study's people each paired with the robot.

use std::path::PathBuf;

use anyhow::Context;
use experiments::run::Progress;
use recognizer::ModelFile;
use robot::run::{run_closed_loop_reporting, RunOptions};
use robot::{ControllerSpec, RobotParams};

use scenarios::cli::{check_jobs, check_trials, load_study};

/// Arguments of `comanip closed-loop`.
#[derive(Debug, clap::Args)]
#[command(
    about = "Pair the study's virtual people with a robot partner and report how it does",
    long_about = "Pair each trial's person 1 (hard, soft or follower) with the robot at handle 2 \
                  (an admittance-controlled arm on a mobile base) driven by a controller, and \
                  simulate the same trials human-human beside it.\n\n\
                  Writes DIR/<controller>/ (a dataset; partner 2 is the robot), \
                  DIR/<controller>-state/<trial>.csv (the controller's internal state per control \
                  step), DIR/report.md and DIR/report.json (success, time to goal, stretch, the \
                  person's work, push-pull rounds per person class and controller, the \
                  human-human dyads beside them, the issue's targets). Controllers: follower, \
                  leader (= leader:person, an oracle told the person's goal), leader:wrong, \
                  leader:own, leader:N, recognizer (needs --model), travel (the recognizer's \
                  rules without a recognizer: leads where the tray travels)."
)]
pub struct Args {
    /// Study file (TOML); default: the built-in icmi23 study.
    #[arg(long, value_name = "FILE")]
    pub study: Option<PathBuf>,
    /// Controller(s), comma-separated or repeated: follower, leader,
    /// leader:wrong, leader:own, leader:N, recognizer, travel.
    #[arg(long, value_name = "NAME", required = true, value_delimiter = ',')]
    pub controller: Vec<String>,
    /// Model file (`comanip train`) for the recognizer controller.
    #[arg(long, value_name = "M")]
    pub model: Option<PathBuf>,
    /// Run only the first N interactions of the study.
    #[arg(long, value_name = "N")]
    pub trials: Option<usize>,
    /// Override the study's seed.
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// The robot's outer control rate, Hz (200 or 1000).
    #[arg(long, value_name = "HZ", default_value_t = 200.0)]
    pub control_rate: f64,
    /// Worker threads (default: the available cores).
    #[arg(long, value_name = "J")]
    pub jobs: Option<usize>,
    /// Replace an existing output folder (one holding a report.json).
    #[arg(long)]
    pub force: bool,
    /// Output folder.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let study = load_study(args.study.as_deref(), args.seed, &[])?;
    check_trials(args.trials, &study)?;
    let mut controllers = Vec::new();
    for c in &args.controller {
        let cs = ControllerSpec::parse(c).context("--controller")?;
        if controllers.contains(&cs) {
            anyhow::bail!("--controller: `{}` is given twice", cs.name());
        }
        controllers.push(cs);
    }
    let mf = match &args.model {
        Some(p) => Some(ModelFile::load(p)?),
        None => None,
    };
    if mf.is_some() && !controllers.iter().any(ControllerSpec::needs_model) {
        anyhow::bail!("--model is given but no controller uses it (add --controller recognizer)");
    }
    // Before any simulation: the output folder can be written (the runner
    // makes it only after the human-human trials).
    experiments::io::probe_out_dir(&args.out)?;
    if args.out.exists() && !args.force {
        let empty = std::fs::read_dir(&args.out)
            .with_context(|| format!("cannot read {}", args.out.display()))?
            .next()
            .is_none();
        if !empty {
            anyhow::bail!(
                "{}: output folder exists and is not empty (use --force to replace it)",
                args.out.display()
            );
        }
    }
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    let jobs = check_jobs(args.jobs, cores)?;
    let params = RobotParams {
        control_rate_hz: args.control_rate,
        ..RobotParams::default()
    };
    params
        .validate(study.rig.physics_dt)
        .context("--control-rate")?;
    let specs = study.trial_specs(args.trials);
    let options = RunOptions {
        controllers,
        params,
        jobs,
        force: args.force,
    };
    let start = std::time::Instant::now();
    // Progress on stderr (a bar with an ETA on a terminal, lines otherwise),
    // as `reproduce` prints it; stdout and the output folder are unchanged.
    let progress = Progress::new("closed-loop");
    progress.say(format!(
        "{} trials x {} controller(s) + human-human, {jobs} worker(s)",
        specs.len(),
        options.controllers.len()
    ));
    let report = run_closed_loop_reporting(
        &study,
        &specs,
        &options,
        mf.as_ref().map(|m| &m.pipeline),
        Some(&args.out),
        &|stage, done, total| progress.step(stage, done, total),
    )?;
    out!("{}", report.markdown())?;
    outln!(
        "\n{} trials x {} controller(s) + human-human in {:.1} s; wrote {}",
        specs.len(),
        options.controllers.len(),
        start.elapsed().as_secs_f64(),
        args.out.display()
    )?;
    Ok(())
}
