//! The built-in study files parse, validate, round-trip through TOML and
//! expand into the trials they describe.

use recording::Importance;
use scenarios::{Study, FIVE_GOALS_TOML, QUICK_TOML};

fn quick() -> Study {
    Study::from_toml(QUICK_TOML, "quick.toml").unwrap()
}

#[test]
fn built_in_studies_are_valid() {
    let d = Study::default_study();
    assert_eq!(d.name, "icmi23");
    assert_eq!(d.interactions, 619);
    assert_eq!(d.goals.angles_deg, [-40.0, 0.0, 40.0]);
    assert_eq!(d.goals.distance, 2.4);
    assert_eq!(d.rig.log_rate_hz, 200.0);
    let q = quick();
    assert_eq!(q.interactions, 150);
    let f = Study::from_toml(FIVE_GOALS_TOML, "five_goals.toml").unwrap();
    assert_eq!(f.goals.angles_deg.len(), 5);
    let specs = f.trial_specs(Some(20));
    assert!(specs.iter().all(|s| s.goals.len() == 5));
    // Goals of a five-goal study are used beyond g3.
    let all = f.trial_specs(None);
    assert!(all
        .iter()
        .any(|s| s.partners.iter().any(|p| p.goal == Some(5))));
}

#[test]
fn files_on_disk_equal_the_embedded_ones() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/");
    let a = Study::from_file(format!("{dir}icmi23.toml")).unwrap();
    assert_eq!(
        a.to_toml().unwrap(),
        Study::default_study().to_toml().unwrap()
    );
    let q = Study::from_file(format!("{dir}quick.toml")).unwrap();
    assert_eq!(q.to_toml().unwrap(), quick().to_toml().unwrap());
}

#[test]
fn study_round_trips_through_its_toml() {
    for s in [Study::default_study(), quick()] {
        let text = s.to_toml().unwrap();
        let back = Study::from_toml(&text, "round-trip").unwrap();
        assert_eq!(back.to_toml().unwrap(), text);
        assert_eq!(back.trial_specs(Some(30)), s.trial_specs(Some(30)));
    }
}

#[test]
fn first_n_trials_do_not_depend_on_n() {
    let s = Study::default_study();
    let all = s.trial_specs(None);
    assert_eq!(all.len(), 619);
    let some = s.trial_specs(Some(37));
    assert_eq!(&all[..37], &some[..]);
    // Capped at the study size.
    assert_eq!(s.trial_specs(Some(10_000)).len(), 619);
}

#[test]
fn trial_ids_seeds_and_dyads() {
    let s = Study::default_study();
    let all = s.trial_specs(None);
    assert_eq!(all[0].id, "t0000");
    assert_eq!(all[618].id, "t0618");
    let mut seeds: Vec<u64> = all.iter().map(|t| t.seed).collect();
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), all.len(), "trial seeds must differ");
    let mut dyads: Vec<&str> = all.iter().map(|t| t.dyad.as_str()).collect();
    dyads.dedup();
    assert_eq!(dyads.len(), 24, "24 dyads in consecutive blocks");
    // Traits are fixed within a dyad and differ between dyads and persons.
    for w in all.windows(2) {
        if w[0].dyad == w[1].dyad {
            assert_eq!(w[0].traits, w[1].traits);
        } else {
            assert_ne!(w[0].traits, w[1].traits);
        }
    }
    assert_ne!(all[0].traits[0], all[0].traits[1]);
    for t in &all {
        t.validate().unwrap();
        assert!((0.8..=1.6).contains(&t.beep_time));
        assert!((1.4..=2.3).contains(&t.traits[0].step_frequency));
    }
}

#[test]
fn configuration_mix_follows_the_weights() {
    let s = Study::default_study();
    let all = s.trial_specs(None);
    let (mut same, mut diff, mut follow) = (0usize, 0usize, 0usize);
    let mut goal_use = [0usize; 3];
    for t in &all {
        let [a, b] = t.partners;
        for p in [a, b] {
            if let Some(g) = p.goal {
                goal_use[g - 1] += 1;
            }
        }
        if a.importance == Importance::Follower || b.importance == Importance::Follower {
            assert!(a.importance != b.importance, "never two followers");
            follow += 1;
        } else if a.goal == b.goal {
            same += 1;
        } else {
            diff += 1;
        }
    }
    // Weights: same 3, different 4.75, follower 2.25 (of 10).
    let n = all.len() as f64;
    let near = |count: usize, w: f64| ((count as f64 / n) - w / 10.0).abs() < 0.06;
    assert!(near(same, 3.0), "same {same}");
    assert!(near(diff, 4.75), "diff {diff}");
    assert!(near(follow, 2.25), "follow {follow}");
    assert!(goal_use.iter().all(|&c| c > 150), "{goal_use:?}");
    // Partner order is randomised: follower appears as partner 1 and 2.
    assert!(all
        .iter()
        .any(|t| t.partners[0].importance == Importance::Follower));
    assert!(all
        .iter()
        .any(|t| t.partners[1].importance == Importance::Follower));
}

#[test]
fn seed_changes_the_trials() {
    let mut s = quick();
    let a = s.trial_specs(Some(5));
    s.set_seed(99).unwrap();
    let b = s.trial_specs(Some(5));
    assert_ne!(a, b);
    assert!(s.set_seed(u64::MAX).is_err());
}

#[test]
fn set_param_overrides_and_validates() {
    let mut s = quick();
    s.set_param("noise.mocap_sigma", 2e-4).unwrap();
    assert_eq!(s.noise.mocap_sigma, 2e-4);
    assert!(s
        .trial_specs(Some(3))
        .iter()
        .all(|t| t.noise.mocap_sigma == 2e-4));
    s.set_param("noise.force_sigma", 0.05).unwrap();
    assert_eq!(s.noise.force_sigma, [0.05; 3]);
    s.set_param("noise.force_sigma[2]", 0.1).unwrap();
    assert_eq!(s.noise.force_sigma, [0.05, 0.05, 0.1]);
    s.set_param("timing.max_duration", 25.0).unwrap();
    assert_eq!(s.timing.max_duration, 25.0);
    s.set_param("traits.peak_speed", 0.7).unwrap();
    assert!(s
        .trial_specs(Some(20))
        .iter()
        .all(|t| t.traits[0].peak_speed == 0.7));
    s.set_param("traits.pulse_pause", 0.5).unwrap();
    assert!(s
        .trial_specs(Some(2))
        .iter()
        .all(|t| t.traits[1].pulse_pause == 0.5));
    s.set_param("traits.stiffness_along.normal[0]", 350.0)
        .unwrap();
    s.set_param("interactions", 40.0).unwrap();
    assert_eq!(s.trial_specs(None).len(), 40);
    s.set_param("variability.gait_scale", 2.0).unwrap();
    assert!(s.trial_specs(Some(2)).iter().all(|t| t.gait_scale == 2.0));

    let e = s
        .set_param("noise.mocap_sigm", 1.0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown study parameter `noise.mocap_sigm`"),
        "{e}"
    );
    assert!(
        e.contains("`noise.mocap_sigma`") && e.contains("sections") && e.contains("timing"),
        "{e}"
    );
    let e = s
        .set_param("variability.gait_lock_probability", 1.5)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("variability.gait_lock_probability") && e.contains("0 ..= 1"),
        "{e}"
    );
    let e = s.set_param("interactions", 2.5).unwrap_err().to_string();
    assert!(e.contains("whole number"), "{e}");
    assert!(s.set_param("name", 1.0).is_err());
    assert!(s.set_param("rig", 1.0).is_err());
    // A failed override leaves the study as it was.
    assert_eq!(s.variability.gait_lock_probability, 0.55);
}

/// The quick and five-goal studies are the default study shortened or laid
/// out with other goals: the same people, artifacts, noise, rig and timing.
/// A calibration change made in one study file and not in the others fails
/// here (the three files repeat these sections).
#[test]
fn quick_and_five_goal_studies_share_the_default_population() {
    let d = Study::default_study();
    let five = Study::from_toml(FIVE_GOALS_TOML, "five_goals.toml").unwrap();
    for s in [quick(), five] {
        assert_eq!(
            s.traits, d.traits,
            "{}: [traits] differ from icmi23",
            s.name
        );
        assert_eq!(
            s.variability, d.variability,
            "{}: [variability] differs from icmi23",
            s.name
        );
        assert_eq!(s.noise, d.noise, "{}: [noise] differs from icmi23", s.name);
        assert_eq!(s.rig, d.rig, "{}: [rig] differs from icmi23", s.name);
        assert_eq!(
            s.timing, d.timing,
            "{}: [timing] differs from icmi23",
            s.name
        );
    }
}
