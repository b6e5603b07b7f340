//! In a conflict the partner who ends up conceding shows negative power
//! (F·v < 0) for a sustained stretch while it is dragged ("opposing"
//! behaviour, paper section 3.1.1), measured on the recorded force and the
//! mocap velocity.
mod common;
use common::*;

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
    for (i, c) in configs.iter().enumerate() {
        let out = run(&spec(&format!("drag-{i}"), *c, 300 + i as u64));
        let r = &out.recording;
        let conceded: Vec<usize> = (0..2)
            .filter(|&k| out.outcome.conceded_at[k].is_some())
            .collect();
        assert_eq!(
            conceded.len(),
            1,
            "trial {i}: exactly one partner concedes: {:?}",
            out.outcome
        );
        let k = conceded[0];
        let tc = out.outcome.conceded_at[k].unwrap();
        let p = power(r, k);
        // From the start of the push to a little after the concession.
        let (i0, i1) = (r.index_at(r.beep_time), r.index_at(tc + 1.0).min(r.len()));
        let run_neg = longest_run(&p[i0..i1], r.dt(), |v| v < -0.1);
        assert!(
            run_neg >= 0.15,
            "trial {i}: partner {} negative-power run {run_neg:.3} s",
            k + 1
        );
        // The winner does not oppose for as long.
        let w = power(r, 1 - k);
        let run_w = longest_run(&w[i0..i1], r.dt(), |v| v < -0.1);
        assert!(
            run_w < run_neg,
            "trial {i}: winner run {run_w:.3} s vs loser {run_neg:.3} s"
        );
        checked += 1;
    }
    assert_eq!(checked, configs.len());
}
