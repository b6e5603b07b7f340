//! The same seed gives the same cell results with 1 or 2 threads.

use experiments::results::CellKey;
use experiments::run::{run_cells, Progress};
use experiments::study::{load, simulate_subset, StudySource};

#[test]
fn same_seed_same_metrics_for_one_or_two_threads() {
    let loaded = load(&StudySource::Quick).unwrap();
    let quiet = Progress::new("test").silenced();
    let only: Vec<usize> = (0..24).collect();
    let trials = simulate_subset(&loaded, 11, Some(&only), &quiet).unwrap();
    let keys = vec![
        CellKey::default_for("adaboost"),
        CellKey::new("adaboost", 3, 40, "pca:4"),
    ];
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                run_cells(
                    &trials,
                    &recognizer::PipelineParams::default(),
                    &keys,
                    &experiments::ModelParams::default(),
                    11,
                    &quiet,
                )
                .unwrap()
            })
    };
    let a = run(1);
    let b = run(2);
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    assert_eq!(a.cells.len(), 2);
}

#[test]
fn cached_cells_equal_uncached_ones() {
    use experiments::results::LabelUse;
    use experiments::run::{run_cell, CellCache};
    let loaded = load(&StudySource::Quick).unwrap();
    let quiet = Progress::new("test").silenced();
    let only: Vec<usize> = (0..24).collect();
    let trials = simulate_subset(&loaded, 12, Some(&only), &quiet).unwrap();
    let base = recognizer::PipelineParams::default();
    let mp = experiments::ModelParams::default();
    let mut truth = CellKey::default_for("adaboost");
    truth.labels = LabelUse::Truth;
    let mut vs_truth = CellKey::default_for("forest");
    vs_truth.labels = LabelUse::PipelineVsTruth;
    // cells sharing windows and reductions, in an order that reuses them
    let keys = [
        CellKey::default_for("adaboost"),
        CellKey::default_for("forest"),
        CellKey::new("adaboost", 2, 40, "pca:4"),
        CellKey::new("forest", 2, 40, "pca:4"),
        truth,
        vs_truth,
    ];
    let cache = CellCache::new(&trials, 12);
    for k in &keys {
        let (cached, _) = cache.run_cell(&base, k, &mp).unwrap();
        let (alone, _) = run_cell(&trials, &base, k, &mp, 12).unwrap();
        assert_eq!(
            serde_json::to_string(&cached).unwrap(),
            serde_json::to_string(&alone).unwrap(),
            "{}",
            k.describe()
        );
    }
}
