//! The online recognizer gives the same features (bit for bit), raw labels
//! and voted intents, sample by sample, as the offline path (signal matrix +
//! `features_at`, the feature extraction of training, + classify + voting)
//! on the same stream.

use crate::common;

use proptest::prelude::*;
use recognizer::features::{features_at, signal_matrix, FeatureSet};
use recognizer::pipeline::{train, PipelineParams};
use recognizer::power::dyad_sample;
use recognizer::reduce::ReduceSpec;
use recognizer::vote::vote_sequence;
use recognizer::window::WindowStream;
use recognizer::OnlineRecognizer;

fn check(set: FeatureSet, window: usize, reduce: ReduceSpec, goal: usize, seed: u64) {
    let trials = common::study(8, seed);
    let mut params = PipelineParams::default();
    params.features.set = set;
    params.features.window = window;
    params.reduce = reduce;
    let (pipe, _) = train(&trials, &params, seed, common::NearestCentroid::fit).unwrap();
    let probe = common::synthetic_trial(99, goal, [0.2, 0.3], seed + 7);
    let rec = &probe.recording;
    let raw = pipe.predict_stream(rec).unwrap();
    let nc = pipe.n_classes();
    let offline = [
        vote_sequence(&raw[0], params.evaluation.vote_buffer, nc),
        vote_sequence(&raw[1], params.evaluation.vote_buffer, nc),
    ];
    let s = set.n_signals(rec.n_goals());
    let m = [signal_matrix(rec, 0, set), signal_matrix(rec, 1, set)];
    let mut stream = WindowStream::new(s, window, rec.sample_rate_hz).unwrap();
    let mut off = vec![0.0; params.features.n_features(rec.n_goals())];
    let mut online = OnlineRecognizer::new(&pipe, &rec.goals).unwrap();
    for i in 0..rec.len() {
        let v = online.push(&dyad_sample(rec, i));
        for (k, mk) in m.iter().enumerate() {
            match features_at(mk, i, &mut stream, &mut off) {
                Some(()) => {
                    let on = online.features(k).expect("online window full");
                    // bit for bit (`==` would let -0.0 pass for 0.0)
                    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(on), bits(&off), "partner {k} sample {i}");
                }
                None => assert!(online.features(k).is_none(), "sample {i}"),
            }
        }
        assert_eq!(
            online.last_raw()[0],
            if i >= window { raw[0][i] } else { None }
        );
        assert_eq!(
            online.last_raw()[1],
            if i >= window { raw[1][i] } else { None }
        );
        assert_eq!(v, [offline[0][i], offline[1][i]], "sample {i}");
    }
    // The recognizer is not trivially constant: it leaves idle.
    assert!(offline[0].iter().any(|l| !l.is_idle()));
}

#[test]
fn online_equals_offline_for_the_paper_default() {
    check(FeatureSet::One, 60, ReduceSpec::Lda(None), 3, 1);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]
    #[test]
    fn online_equals_offline(set in 1u32..=3, window in 2usize..90, red in 0usize..3, goal in 1usize..=3, seed in 0u64..1000) {
        let reduce = match red { 0 => ReduceSpec::None, 1 => ReduceSpec::Pca(3), _ => ReduceSpec::Lda(None) };
        check(FeatureSet::from_number(set).unwrap(), window, reduce, goal, seed);
    }
}
