//! Fits our SVM-ECOC, MLP and random forest (100 trees, scikit-learn's
//! defaults) on reduced train/test matrices written by
//! `bench/sklearn_compare.py` (header `group,label,z0,...`) and prints one
//! JSON line per model: fit time, macro-F1 over the goal classes (labels
//! starting with `g`) and the mean time to score one window.
//!
//! ```text
//! cargo run --release -p classifiers --example fit_csv -- train.csv test.csv \
//!     [--svm-scale S] [--svm-c C] [--mlp-a A1 A2] [--mlp-lambda L] [--tuned]
//! ```

use std::collections::BTreeMap;
use std::time::Instant;

use classifiers::forest::ForestParams;
use classifiers::mlp::MlpParams;
use classifiers::svm::{KernelScale, SvmParams};
use classifiers::{Classifier, TrainSet};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

struct Table {
    groups: Vec<String>,
    labels: Vec<String>,
    x: Vec<f64>,
    d: usize,
}

fn read(path: &str) -> Result<Table, String> {
    let mut r = csv::Reader::from_path(path).map_err(|e| format!("{path}: {e}"))?;
    let header = r
        .headers()
        .map_err(|e| format!("{path}: line 1: {e}"))?
        .clone();
    if header.len() < 3 || &header[0] != "group" || &header[1] != "label" {
        return Err(format!(
            "{path}: line 1: expected header `group,label,z0,...`"
        ));
    }
    let d = header.len() - 2;
    let mut t = Table {
        groups: Vec::new(),
        labels: Vec::new(),
        x: Vec::new(),
        d,
    };
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|e| format!("{path}: line {line}: {e}"))?;
        t.groups.push(rec[0].to_string());
        t.labels.push(rec[1].to_string());
        for (j, v) in rec.iter().skip(2).enumerate() {
            let v: f64 = v.parse().map_err(|e| {
                format!("{path}: line {line}, column {}: `{v}`: {e}", &header[j + 2])
            })?;
            t.x.push(v);
        }
    }
    Ok(t)
}

fn macro_f1_goals(classes: &[String], truth: &[usize], pred: &[usize]) -> f64 {
    let mut f1s = Vec::new();
    for (c, name) in classes.iter().enumerate() {
        if !name.starts_with('g') || !truth.contains(&c) {
            continue;
        }
        let tp = truth
            .iter()
            .zip(pred)
            .filter(|&(&t, &p)| t == c && p == c)
            .count() as f64;
        let fp = truth
            .iter()
            .zip(pred)
            .filter(|&(&t, &p)| t != c && p == c)
            .count() as f64;
        let fneg = truth
            .iter()
            .zip(pred)
            .filter(|&(&t, &p)| t == c && p != c)
            .count() as f64;
        let p = if tp + fp > 0.0 { tp / (tp + fp) } else { 0.0 };
        let r = if tp + fneg > 0.0 {
            tp / (tp + fneg)
        } else {
            0.0
        };
        f1s.push(if p + r > 0.0 {
            2.0 * p * r / (p + r)
        } else {
            0.0
        });
    }
    f1s.iter().sum::<f64>() / f1s.len().max(1) as f64
}

/// The held-out windows a fitted model is scored on.
struct Eval<'a> {
    test: &'a Table,
    y: &'a [usize],
    classes: &'a [String],
}

/// Fits one model (timed, drawing from the one seeded RNG in order), prints
/// its JSON line and returns it.
fn fit_and_report<M: Classifier>(
    name: &str,
    eval: &Eval,
    rng: &mut ChaCha8Rng,
    fit: impl FnOnce(&mut ChaCha8Rng) -> classifiers::Result<M>,
) -> Result<M, String> {
    let t = Instant::now();
    let model = fit(rng).map_err(|e| e.to_string())?;
    report(
        name,
        t.elapsed().as_secs_f64(),
        &model,
        eval.test,
        eval.y,
        eval.classes,
    );
    Ok(model)
}

fn report(
    name: &str,
    fit_s: f64,
    model: &dyn Classifier,
    test: &Table,
    y: &[usize],
    classes: &[String],
) {
    let d = test.d;
    let pred: Vec<usize> = test.x.chunks_exact(d).map(|r| model.predict(r)).collect();
    let f1 = macro_f1_goals(classes, y, &pred);
    // Mean time per window, repeated until at least 0.2 s.
    let mut n = 0usize;
    let t = Instant::now();
    while t.elapsed().as_secs_f64() < 0.2 {
        for r in test.x.chunks_exact(d) {
            std::hint::black_box(model.predict(std::hint::black_box(r)));
            n += 1;
        }
    }
    let one = t.elapsed().as_secs_f64() / n as f64;
    println!(
        "{}",
        serde_json::json!({"model": name, "fit_s": fit_s, "macro_f1_goals": f1, "predict_one_s": one})
    );
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        return Err("usage: fit_csv TRAIN.csv TEST.csv [--svm-scale S] [--svm-c C] [--mlp-a A1 A2] [--mlp-lambda L] [--tuned]".into());
    }
    let (mut scale, mut c, mut a, mut lambda, mut tuned) = (None, 1.0, (2.0, 2.0), 1e-5, false);
    let num = |i: usize| -> Result<f64, String> {
        args.get(i)
            .ok_or_else(|| format!("{} needs a value", args[i - 1]))?
            .parse()
            .map_err(|e| format!("{}: {e}", args[i - 1]))
    };
    let mut i = 2;
    while i < args.len() {
        match args[i].as_str() {
            "--svm-scale" => {
                scale = Some(num(i + 1)?);
                i += 2;
            }
            "--svm-c" => {
                c = num(i + 1)?;
                i += 2;
            }
            "--mlp-a" => {
                a = (num(i + 1)?, num(i + 2)?);
                i += 3;
            }
            "--mlp-lambda" => {
                lambda = num(i + 1)?;
                i += 2;
            }
            "--tuned" => {
                tuned = true;
                i += 1;
            }
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    let train = read(&args[0])?;
    let test = read(&args[1])?;
    if train.d != test.d {
        return Err(format!("train has {} columns, test {}", train.d, test.d));
    }
    let classes: Vec<String> = {
        let mut v = train.labels.clone();
        v.sort();
        v.dedup();
        v
    };
    let idx = |l: &str| {
        classes
            .binary_search_by(|c| c.as_str().cmp(l))
            .map_err(|_| format!("label `{l}` not in training set"))
    };
    let y: Vec<usize> = train
        .labels
        .iter()
        .map(|l| idx(l))
        .collect::<Result<_, _>>()?;
    let y_test: Vec<usize> = test
        .labels
        .iter()
        .map(|l| idx(l))
        .collect::<Result<_, _>>()?;
    let mut gid = BTreeMap::new();
    let groups: Vec<u32> = train
        .groups
        .iter()
        .map(|g| {
            let n = gid.len() as u32;
            *gid.entry(g.clone()).or_insert(n)
        })
        .collect();
    let data = TrainSet::new(train.x.clone(), train.d, y, classes.len(), groups)
        .map_err(|e| e.to_string())?;
    let eval = Eval {
        test: &test,
        y: &y_test,
        classes: &classes,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0);

    let ks = scale.map_or(KernelScale::Auto, KernelScale::Fixed);
    let svm = fit_and_report("svm", &eval, &mut rng, |rng| {
        SvmParams::fixed(ks, c).check()?.fit(&data, rng)
    })?;
    eprintln!("svm: {} support vectors", svm.n_support());

    let mlp = fit_and_report("mlp", &eval, &mut rng, |rng| {
        MlpParams::fixed(a.0, a.1, lambda).check()?.fit(&data, rng)
    })?;
    eprintln!(
        "mlp: widths {:?}, train loss {:.4}",
        mlp.widths(),
        mlp.train_loss()
    );

    fit_and_report("forest", &eval, &mut rng, |rng| {
        ForestParams::default().check()?.fit(&data, rng)
    })?;

    if tuned {
        let svm = fit_and_report("svm_tuned", &eval, &mut rng, |rng| {
            SvmParams::default().check()?.fit(&data, rng)
        })?;
        eprintln!(
            "svm_tuned: scale {:.4}, C {:.4}",
            svm.kernel_scale(),
            svm.box_constraint()
        );
        let mlp = fit_and_report("mlp_tuned", &eval, &mut rng, |rng| {
            MlpParams::default().check()?.fit(&data, rng)
        })?;
        eprintln!(
            "mlp_tuned: widths {:?}, (a1, a2, lambda) {:?}",
            mlp.widths(),
            mlp.hyper()
        );
    }
    Ok(())
}
