//! Per-sample latency of the online recognizer (both partners): AdaBoost,
//! feature set 1, window 60, LDA — the paper's configuration. Target: about
//! 2 µs per sample. Also the sliding window stream alone and the batch
//! feature function (the pre-sliding per-sample cost) alone.

#[path = "../tests/integration/common/mod.rs"]
mod common;

use classifiers::{Classifier, ModelKind};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use recognizer::features::{FeatureSet, WindowScratch};
use recognizer::pipeline::{train, PipelineParams};
use recognizer::power::dyad_sample;
use recognizer::window::WindowStream;
use recognizer::OnlineRecognizer;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let trials = common::study(30, 1);
    let params = PipelineParams::default();
    let (pipe, _) = train(&trials, &params, 1, |ts, rng| {
        Ok(classifiers::fit(
            ModelKind::Adaboost,
            &classifiers::ModelParams::default(),
            ts,
            rng,
        )?)
    })
    .expect("AdaBoost training on the fixture study");
    let rec = &trials[0].recording;
    let samples: Vec<_> = (0..rec.len()).map(|i| dyad_sample(rec, i)).collect();
    let mut online = OnlineRecognizer::new(&pipe, &rec.goals).unwrap();
    // fill the window first
    for s in &samples[..100] {
        online.push(s);
    }
    let mut i = 0;
    c.bench_function(
        "online push (adaboost, fs1, w60, lda), both partners",
        |b| {
            b.iter(|| {
                i = (i + 1) % samples.len();
                black_box(online.push(black_box(&samples[i])))
            })
        },
    );

    // The stages after the window statistics, one partner: scaler + LDA +
    // AdaBoost (`classify`), and AdaBoost's class scores alone.
    let feat = online.features(0).expect("window full").to_vec();
    let mut ps = pipe.scratch();
    c.bench_function("classify: scaler + lda + adaboost (one partner)", |b| {
        b.iter(|| black_box(pipe.classify(black_box(&feat), &mut ps)))
    });
    let mut scaled = vec![0.0; feat.len()];
    let mut reduced = vec![0.0; pipe.reducer.out_dim()];
    pipe.scaler.apply(&feat, &mut scaled);
    pipe.reducer.apply(&scaled, &mut reduced);
    let mut scores = vec![0.0; pipe.n_classes()];
    c.bench_function("adaboost scores alone (one partner)", |b| {
        b.iter(|| {
            pipe.model.scores(black_box(&reduced), &mut scores);
            black_box(scores[0])
        })
    });

    let s = FeatureSet::One.n_signals(3);
    let rows: Vec<f64> = (0..61 * s).map(|i| (i as f64 * 0.37).sin()).collect();
    let mut scratch = WindowScratch::new(s);
    let mut out = vec![0.0; 8 * s];
    let mut stream = WindowStream::new(s, 60, 200.0).unwrap();
    let mut k = 0;
    c.bench_function("WindowStream push + features fs1 w60 (one partner)", |b| {
        b.iter(|| {
            k = (k + 1) % 61;
            stream.push(black_box(&rows[k * s..(k + 1) * s]));
            stream.features(&mut out);
            black_box(out[0])
        })
    });
    // Worst case: the anchor sample (once per W), which recomputes the
    // window's sums and suffix min/max from the ring.
    let mut poised = WindowStream::new(s, 60, 200.0).unwrap();
    for k in 0..120 {
        poised.push(&rows[(k % 61) * s..(k % 61 + 1) * s]);
    }
    assert_eq!(poised.len() % 60, 0, "next push is an anchor");
    c.bench_function("WindowStream anchor push + features (worst case)", |b| {
        b.iter_batched_ref(
            || poised.clone(),
            |st| {
                st.push(black_box(&rows[..s]));
                st.features(&mut out);
                black_box(out[0])
            },
            BatchSize::SmallInput,
        )
    });
    c.bench_function("window_features fs1 w60 (one partner)", |b| {
        b.iter(|| {
            recognizer::features::window_features(
                black_box(&rows),
                s,
                200.0,
                &mut scratch,
                &mut out,
            );
            black_box(out[0])
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
