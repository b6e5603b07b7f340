//! `comanip stream`: the online recognizer on CSV samples read from stdin.
//!
//! The first line is a header naming the columns as in the dataset format:
//! `t` and, for partner 1 and 2, force `f<k>_x,f<k>_y,f<k>_z`, handle
//! position `p<k>_x,...` and velocity `v<k>_x,...` (any order; other
//! columns are ignored). Each partner's voted intent is printed when it
//! changes (and once at the first sample): `t=1.235, partner=1, intent=g2`;
//! with a model that has an intent-strength recognizer, each partner's
//! strength once it is known: `t=1.735, partner=1, strength=hard`.

use std::io::{BufRead, Write};
use std::path::PathBuf;

use anyhow::{bail, Context};
use recognizer::power::{DyadSample, HandleSample};
use recognizer::{ModelFile, OnlineRecognizer};
use recording::Goal;

/// Arguments of `comanip stream`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Model file written by `comanip train`.
    #[arg(long)]
    pub model: PathBuf,
    /// Goal positions `x,y;x,y;...` (metres, world frame); default: the
    /// training goals stored in the model file.
    #[arg(long)]
    pub goals: Option<String>,
}

/// Parses `x,y;x,y;...`.
pub fn parse_goals(s: &str) -> anyhow::Result<Vec<Goal>> {
    s.split(';')
        .filter(|p| !p.trim().is_empty())
        .enumerate()
        .map(|(i, p)| {
            let v: Vec<&str> = p.split(',').collect();
            if v.len() != 2 {
                bail!("--goals: goal {} is `{p}`, expected `x,y`", i + 1);
            }
            let x: f64 = v[0]
                .trim()
                .parse()
                .with_context(|| format!("--goals: goal {} x `{}`", i + 1, v[0]))?;
            let y: f64 = v[1]
                .trim()
                .parse()
                .with_context(|| format!("--goals: goal {} y `{}`", i + 1, v[1]))?;
            if !(x.is_finite() && y.is_finite()) {
                bail!(
                    "--goals: goal {} is `{p}`, expected finite metres `x,y`",
                    i + 1
                );
            }
            Ok(Goal {
                name: format!("g{}", i + 1),
                position: [x, y],
            })
        })
        .collect()
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<()> {
    let mf = ModelFile::load(&args.model)?;
    let pipe = mf.pipeline;
    let goals = match &args.goals {
        Some(g) => parse_goals(g)?,
        None => pipe.goals.clone(),
    };
    let mut rec = OnlineRecognizer::new(&pipe, &goals)?;
    let stdin = std::io::stdin();
    let mut lines = stdin.lock().lines();
    let header = match lines.next() {
        Some(h) => h.context("stdin: cannot read the header line")?,
        None => bail!("stdin: empty input, expected a CSV header `t,f1_x,...,v2_z`"),
    };
    let cols: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
    let find = |name: &str| -> anyhow::Result<usize> {
        cols.iter()
            .position(|c| c == name)
            .with_context(|| format!("stdin line 1: header has no column `{name}`"))
    };
    let t_col = find("t")?;
    // idx[k][signal][axis], in the dataset's column order (force, position,
    // velocity; x, y, z).
    let mut idx = [[[0usize; 3]; 3]; 2];
    for (k, ik) in idx.iter_mut().enumerate() {
        let names = dataset::handle_columns(k + 1);
        for (i, name) in names.iter().enumerate() {
            ik[i / 3][i % 3] = find(name)?;
        }
    }
    let mut t_prev: Option<f64> = None;
    let out = std::io::stdout();
    let mut out = out.lock();
    let mut last: [Option<recording::Label>; 2] = [None, None];
    let mut told = [false; 2];
    let mut vals = vec![0.0f64; cols.len()];
    for (ln, line) in lines.enumerate() {
        let lineno = ln + 2;
        let line = line.with_context(|| format!("stdin line {lineno}: cannot read"))?;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != cols.len() {
            bail!(
                "stdin line {lineno}: {} fields, the header has {}",
                fields.len(),
                cols.len()
            );
        }
        for (c, f) in fields.iter().enumerate() {
            let v: f64 = f.trim().parse().map_err(|_| {
                anyhow::anyhow!(
                    "stdin line {lineno}, column `{}`: `{f}` is not a number",
                    cols[c]
                )
            })?;
            if !v.is_finite() {
                bail!(
                    "stdin line {lineno}, column `{}`: `{f}` is not finite",
                    cols[c]
                );
            }
            vals[c] = v;
        }
        let t = vals[t_col];
        if let Some(p) = t_prev.filter(|&p| t <= p) {
            bail!("stdin line {lineno}, column `t`: {t} after {p}; times must increase strictly");
        }
        t_prev = Some(t);
        let h = |k: usize| {
            let g = |si: usize| {
                [
                    vals[idx[k][si][0]],
                    vals[idx[k][si][1]],
                    vals[idx[k][si][2]],
                ]
            };
            HandleSample {
                force: g(0),
                position: g(1),
                velocity: g(2),
            }
        };
        let sample: DyadSample = [h(0), h(1)];
        let voted = rec.push(&sample);
        for k in 0..2 {
            if last[k] != Some(voted[k]) {
                writeln!(
                    out,
                    "t={}, partner={}, intent={}",
                    vals[t_col],
                    k + 1,
                    voted[k]
                )?;
                last[k] = Some(voted[k]);
            }
            if let (false, Some(st)) = (told[k], rec.strength()[k]) {
                writeln!(out, "t={}, partner={}, strength={st}", vals[t_col], k + 1)?;
                told[k] = true;
            }
        }
    }
    out.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goals_parse() {
        let g = parse_goals("1.5,2;0,2.4").unwrap();
        assert_eq!(g.len(), 2);
        assert_eq!(g[1].position, [0.0, 2.4]);
        assert!(parse_goals("1,2,3").is_err());
        assert!(parse_goals("a,2").is_err());
        let e = parse_goals("1,2;NaN,2").unwrap_err().to_string();
        assert!(e.contains("goal 2") && e.contains("finite"), "{e}");
    }
}
