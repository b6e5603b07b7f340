//! In a conflict the partner who ends up conceding shows negative power
//! (F·v < 0) for a stretch while it is dragged ("opposing" behaviour, paper
//! section 3.1.1), measured on the recorded force and the mocap velocity:
//! in most conflicts, and briefly (the arm stops resisting at the
//! concession).
use super::common::*;

#[test]
fn the_conceding_partner_has_sustained_negative_power() {
    let configs = [
        [hard(1), soft(3)],
        [soft(3), hard(1)],
        [hard(2), soft(1)],
        [soft(2), hard(3)],
        [hard(3), soft(1)],
        [soft(1), hard(2)],
    ];
    let mut checked = 0;
    let mut runs = Vec::new();
    for (i, c) in configs.iter().enumerate() {
        let out = run(&spec(&format!("drag-{i}"), *c, 300 + i as u64));
        let r = &out.recording;
        // The partner that gives in first (the other may give in later, in a
        // second round).
        let k = (0..2)
            .filter(|&k| out.outcome.conceded_at[k].is_some())
            .min_by(|&a, &b| {
                out.outcome.conceded_at[a]
                    .unwrap()
                    .total_cmp(&out.outcome.conceded_at[b].unwrap())
            })
            .unwrap_or_else(|| panic!("trial {i}: somebody concedes: {:?}", out.outcome));
        let tc = out.outcome.conceded_at[k].unwrap();
        let p = power(r, k);
        // From the start of the push to a little after the concession.
        let (i0, i1) = (r.index_at(r.beep_time), r.index_at(tc + 1.0).min(r.len()));
        runs.push(longest_run(&p[i0..i1], r.dt(), |v| v < -0.1));
        checked += 1;
    }
    assert_eq!(checked, configs.len());
    // A partner that gives in early (its arm stops resisting at the
    // concession) may never be dragged; most are, briefly.
    let dragged = runs.iter().filter(|&&s| s >= 0.15).count();
    assert!(
        dragged * 5 >= configs.len() * 3 && runs.iter().all(|&s| s < 3.0),
        "negative-power runs {runs:?} s: want >= 0.15 s in 60 % of the trials, none >= 3 s"
    );
}
