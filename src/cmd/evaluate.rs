//! `comanip evaluate`: the paper's metrics (section 3.3) of a trained model
//! on a dataset's test interactions, as a table and optionally as JSON.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use recognizer::eval::evaluate;
use recognizer::pipeline::Prepared;
use recognizer::ModelFile;

/// Arguments of `comanip evaluate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Dataset directory.
    #[arg(long)]
    pub data: PathBuf,
    /// Model file written by `comanip train`.
    #[arg(long)]
    pub model: PathBuf,
    /// Also write the metrics as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mf = ModelFile::load(&args.model)?;
    let pipe = mf.pipeline;
    let trials = super::train::load_trials(&args.data)?;
    let prep = Prepared::new(&trials, &pipe.params, pipe.seed)?;
    let m = evaluate(&pipe, &trials, &prep)?;
    print!("{}", m.table());
    if let Some(path) = &args.json {
        let json = serde_json::to_string_pretty(&m)?;
        write_atomic(path, json.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// Writes a file through a temporary file in the same folder and a rename.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let mut f = std::fs::File::create(&tmp)?;
    f.write_all(bytes)?;
    f.sync_all()?;
    drop(f);
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}
