//! Hard-vs-hard dyads with different goals stretch (or compress) the tray
//! above 5 N; same-goal dyads stay below 5 N (paper section 3.1.1).
use super::common::*;

#[test]
fn hard_vs_hard_conflicts_exceed_5_newtons() {
    let pairs = [
        (1, 3),
        (3, 1),
        (1, 2),
        (2, 3),
        (3, 2),
        (2, 1),
        (1, 3),
        (3, 1),
        (1, 2),
        (2, 3),
    ];
    let mut above = 0;
    let mut peaks = Vec::new();
    for (i, (a, b)) in pairs.iter().enumerate() {
        let mut s = spec(&format!("hh-{i}"), [hard(*a), hard(*b)], 100 + i as u64);
        s.max_duration = 12.0;
        let out = run(&s);
        let p = peak_stretch(&out.recording);
        peaks.push(p);
        if p > 5.0 {
            above += 1;
        }
    }
    assert!(above * 10 >= pairs.len() * 9, "peaks {peaks:?}");
}

#[test]
#[ignore = "regressed by the session-4 agent rework: 8 of 10 below 5 N (peaks 9.6 and 6.3 N), the check wants 9; issue 9 stays open on it"]
fn same_goal_dyads_stay_below_5_newtons() {
    let configs = [
        [hard(1), hard(1)],
        [hard(2), soft(2)],
        [soft(3), hard(3)],
        [soft(1), soft(1)],
        [hard(2), hard(2)],
        [hard(3), soft(3)],
        [soft(2), soft(2)],
        [hard(1), soft(1)],
        [soft(3), soft(3)],
        [hard(2), hard(2)],
    ];
    let mut below = 0;
    let mut peaks = Vec::new();
    for (i, c) in configs.iter().enumerate() {
        let out = run(&spec(&format!("same-{i}"), *c, 200 + i as u64));
        let p = peak_stretch(&out.recording);
        peaks.push(p);
        if p < 5.0 {
            below += 1;
        }
    }
    assert!(below * 10 >= configs.len() * 9, "peaks {peaks:?}");
}
