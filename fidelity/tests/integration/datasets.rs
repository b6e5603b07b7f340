//! Whole datasets: classes from the manifest, truth rows skipped without
//! truth, determinism over thread counts, JSON, bad input.

use fidelity::{analyze, Block, ConfigClass, Definitions, Error, Report, Status};

use crate::common::{study, write};

fn report(truth: bool) -> (tempfile::TempDir, Report) {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("d");
    write(&d, &study(4), truth);
    let r = analyze(&d, &Definitions::default()).unwrap();
    (dir, r)
}

#[test]
fn blocks_are_every_trial_and_each_class_of_the_manifest() {
    let (_d, r) = report(true);
    let blocks: Vec<Block> = r.blocks.iter().map(|b| b.block).collect();
    assert_eq!(
        blocks,
        vec![
            Block::All,
            Block::Class(ConfigClass::SameHardHard),
            Block::Class(ConfigClass::DifferentHardSoft),
            Block::Class(ConfigClass::HardFollower),
        ]
    );
    assert_eq!(r.n_trials, 12);
    assert!(r.blocks[1..].iter().all(|b| b.n_trials == 4));
    // Negotiation rows only where there are conflicts; follower rows only
    // with followers.
    let conflict = Block::Class(ConfigClass::DifferentHardSoft);
    let same = Block::Class(ConfigClass::SameHardHard);
    assert!(r.row(conflict, "single_exchange").is_some());
    assert!(r.row(same, "single_exchange").is_none());
    assert!(r.row(same, "follower_travel").is_none());
    assert!(r.row(Block::All, "follower_travel").is_some());
}

#[test]
fn without_truth_the_truth_rows_are_skipped_and_the_rest_is_unchanged() {
    let (_a, with) = report(true);
    let (_b, without) = report(false);
    assert_eq!(without.n_with_truth, 0);
    let mut skipped = 0;
    for (bw, bo) in with.blocks.iter().zip(&without.blocks) {
        assert_eq!(bw.rows.len(), bo.rows.len());
        for (rw, ro) in bw.rows.iter().zip(&bo.rows) {
            assert_eq!(rw.id, ro.id);
            let spec = fidelity::rows::catalogue()
                .into_iter()
                .find(|s| s.id == rw.id)
                .unwrap();
            if spec.truth {
                assert_eq!(ro.status, Status::NeedsTruth, "{}", ro.id);
                assert!(ro.note.as_deref().unwrap().contains("ground truth"));
                assert_ne!(rw.status, Status::NeedsTruth, "{}", rw.id);
                skipped += 1;
            } else {
                assert_eq!(rw.value, ro.value, "{}", rw.id);
                assert_eq!(rw.status, ro.status, "{}", rw.id);
            }
        }
    }
    assert!(skipped >= 10, "{skipped}");
    assert!(without.table().contains("needs ground truth"));
}

#[test]
fn the_report_does_not_depend_on_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().join("d");
    write(&d, &study(3), true);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| analyze(&d, &Definitions::default()).unwrap())
    };
    let one = serde_json::to_string(&run(1)).unwrap();
    let two = serde_json::to_string(&run(2)).unwrap();
    assert_eq!(one, two);
}

#[test]
fn the_json_report_reads_back() {
    let (_d, r) = report(true);
    let text = serde_json::to_string_pretty(&r).unwrap();
    let back: Report = serde_json::from_str(&text).unwrap();
    assert_eq!(back.blocks.len(), r.blocks.len());
    assert_eq!(back.summary(), r.summary());
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let row = &v["blocks"][0]["rows"][0];
    assert_eq!(row["id"], "force_step_within");
    assert_eq!(row["range"]["kind"], "at_least");
    assert_eq!(row["status"], "pass");
}

#[test]
fn bad_input_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope");
    let e = analyze(&missing, &Definitions::default()).unwrap_err();
    assert!(matches!(e, Error::Dataset(_)));
    assert!(e.to_string().contains("no such dataset folder"), "{e}");
    let empty = dir.path().join("empty");
    write(&empty, &[], true);
    let e = analyze(&empty, &Definitions::default()).unwrap_err();
    assert!(e.to_string().contains("has no trials"), "{e}");
    let bad = Definitions {
        min_walk_s: 0.0,
        ..Definitions::default()
    };
    let e = analyze(&empty, &bad).unwrap_err();
    assert!(e.to_string().contains("min_walk_s"), "{e}");
}
