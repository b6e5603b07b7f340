//! The layout-free recognizer (`FeatureSet::Relative`): one model trained on
//! one layout recognizes the goals of layouts with other counts, spacings
//! and orientations, through `evaluate`, the model file and the online
//! recognizer; feature sets 1-3 refuse those layouts.

use crate::common;

use recognizer::eval::evaluate;
use recognizer::pipeline::{train, PipelineParams, Prepared};
use recognizer::power::dyad_sample;
use recognizer::vote::vote_sequence;
use recognizer::{Error, FeatureSet, OnlineRecognizer};
use recording::Goal;

/// `angles` (degrees, 0 = +x) on a circle of 2.4 m, rotated by `rot`.
fn layout(angles: &[f64], rot: f64) -> Vec<Goal> {
    angles
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let r = (a + rot).to_radians();
            Goal {
                name: format!("g{}", i + 1),
                position: [2.4 * r.cos(), 2.4 * r.sin()],
            }
        })
        .collect()
}

/// AdaBoost (the paper's best model): its stumps saturate, so a candidate
/// that beats its rivals by more than any training candidate did still
/// scores as a target. (The nearest-centroid fixture does not: a point far
/// beyond the target centroid is far from it, and on two goals 80 degrees
/// apart it swapped the goals.)
fn adaboost(
    ts: &recognizer::classifiers::TrainSet,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> recognizer::Result<recognizer::classifiers::AnyModel> {
    Ok(recognizer::classifiers::fit(
        recognizer::classifiers::ModelKind::Adaboost,
        &recognizer::classifiers::ModelParams::default(),
        ts,
        rng,
    )?)
}

fn relative() -> PipelineParams {
    let mut p = PipelineParams::default();
    p.features.set = FeatureSet::Relative;
    p.reduce = recognizer::reduce::ReduceSpec::default_for(FeatureSet::Relative);
    p
}

#[test]
fn one_model_recognizes_other_goal_counts_spacings_and_headings() {
    let train_set = common::study(40, 21);
    let p = relative();
    let (model, prep) = train(&train_set, &p, 4, adaboost).unwrap();
    assert_eq!(
        model.feature_names.len(),
        8 * recognizer::features::RELATIVE_SIGNALS
    );
    let own = evaluate(&model, &train_set, &prep).unwrap();
    assert!(
        own.macro_f1_goals > 0.8,
        "in layout: {}",
        own.macro_f1_goals
    );
    for (name, gs) in [
        ("2 goals 80 deg apart", layout(&[-40.0, 40.0], 0.0)),
        (
            "5 goals 30 deg apart",
            layout(&[-60.0, -30.0, 0.0, 30.0, 60.0], 0.0),
        ),
        ("3 goals 60 deg apart", layout(&[-60.0, 0.0, 60.0], 0.0)),
        (
            "icmi23 turned by 120 deg",
            layout(&[-40.0, 0.0, 40.0], 120.0),
        ),
    ] {
        let data = common::study_in(&gs, 30, 22);
        let prep = Prepared::all_test(&data, &model.params).unwrap();
        let m = evaluate(&model, &data, &prep).unwrap();
        assert_eq!(m.confusion.labels.len(), gs.len() + 1, "{name}");
        assert!(
            m.macro_f1_goals > 0.75,
            "{name}: macro-F1 {} ({:?})",
            m.macro_f1_goals,
            m.confusion.counts
        );
        // A paper set's model of the training layout refuses the data.
        if gs.len() != 3 {
            let mut p2 = PipelineParams::default();
            p2.features.set = FeatureSet::Two;
            let (fs2, _) = train(&train_set, &p2, 4, common::NearestCentroid::fit).unwrap();
            let prep2 = Prepared::all_test(&data, &p2).unwrap();
            let e = evaluate(&fs2, &data, &prep2).unwrap_err();
            assert!(matches!(e, Error::ModelMismatch(_)), "{name}: {e}");
        }
    }
}

#[test]
fn online_layout_free_recognizer_matches_offline_on_another_layout() {
    let train_set = common::study(24, 31);
    let (model, _) = train(&train_set, &relative(), 5, common::NearestCentroid::fit).unwrap();
    let gs = layout(&[-70.0, -35.0, 0.0, 35.0, 70.0], 30.0);
    let trial = common::synthetic_trial_in(&gs, 0, 4, [0.2, 0.3], 77);
    let rec = &trial.recording;
    let offline = model.predict_stream(rec).unwrap();
    let mut online = OnlineRecognizer::new(&model, &gs).unwrap();
    let nc = gs.len() + 1;
    let voted: [Vec<_>; 2] = std::array::from_fn(|k| {
        vote_sequence(&offline[k], model.params.evaluation.vote_buffer, nc)
    });
    for i in 0..rec.len() {
        let out = online.push(&dyad_sample(rec, i));
        for k in 0..2 {
            if offline[k][i].is_some() {
                assert_eq!(
                    online.last_raw()[k],
                    offline[k][i],
                    "sample {i} partner {k}"
                );
            }
            assert_eq!(out[k], voted[k][i], "sample {i} partner {k}");
        }
    }
    // The push toward g4 is recognized.
    assert!(voted[0].iter().any(|l| l.goal_index() == Some(4)));
    // A layout-free model takes 1 ..= 62 goals; none is refused.
    assert!(OnlineRecognizer::new(&model, &[]).is_err());
}

#[test]
fn layout_free_model_file_round_trips() {
    use recognizer::classifiers::{AnyModel, ModelKind, ModelParams};
    let train_set = common::study(24, 41);
    let mp = ModelParams::default();
    let (pipe, _) = train(&train_set, &relative(), 6, |ts, rng| {
        Ok::<AnyModel, Error>(recognizer::classifiers::fit(
            ModelKind::Adaboost,
            &mp,
            ts,
            rng,
        )?)
    })
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rel.json");
    recognizer::ModelFile::new(pipe.clone(), mp)
        .save(&path)
        .unwrap();
    let back = recognizer::ModelFile::load(&path).unwrap().pipeline;
    assert_eq!(back.params.features.set, FeatureSet::Relative);
    let data = common::study_in(&layout(&[-50.0, 0.0, 50.0, 100.0], 0.0), 8, 42);
    for t in &data {
        assert_eq!(
            back.predict_stream(&t.recording).unwrap(),
            pipe.predict_stream(&t.recording).unwrap()
        );
    }
}
