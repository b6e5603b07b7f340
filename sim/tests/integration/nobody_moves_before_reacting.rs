//! No partner moves before the beep plus its reaction delay; reaction delays
//! are about 0.25 s on average.
use super::common::*;

#[test]
fn the_tray_stays_put_until_a_partner_reacts() {
    let mut delays = Vec::new();
    for seed in 0..8u64 {
        let c = [
            [hard(1), soft(3)],
            [hard(2), follower()],
            [soft(2), soft(2)],
            [follower(), hard(3)],
        ][seed as usize % 4];
        // The older protocol (the lift follows the reaction to the beep).
        let mut s = spec(&format!("onset-{seed}"), c, 500 + seed);
        s.protocol.lift = sim::LiftTiming::AfterBeep;
        let out = run(&s);
        let r = &out.recording;
        let on = [onset(&out, 0), onset(&out, 1)];
        for (k, &o) in on.iter().enumerate() {
            assert!(
                o >= s.beep_time + 0.08,
                "seed {seed} partner {} acts at {:.3}",
                k + 1,
                o
            );
            delays.push(o - s.beep_time);
        }
        let first = on[0].min(on[1]);
        let i_first = r.index_at(first);
        for k in 0..2 {
            let z0 = r.handles[k].position[10][2];
            let f0 = r.handles[k].force[10];
            for i in 10..i_first {
                let p = r.handles[k].position[i];
                let f = r.handles[k].force[i];
                assert!(
                    (p[2] - z0).abs() < 0.001,
                    "seed {seed}: handle {} moved at {:.3}",
                    k + 1,
                    r.time[i]
                );
                let df = ((f[0] - f0[0]).powi(2) + (f[1] - f0[1]).powi(2) + (f[2] - f0[2]).powi(2))
                    .sqrt();
                assert!(
                    df < 0.5,
                    "seed {seed}: force {} changed by {df:.2} N at {:.3}",
                    k + 1,
                    r.time[i]
                );
            }
            // ...and it does move once they act (the test can fail).
            let i_later = r.index_at(on[0].max(on[1]) + 0.8);
            assert!(
                r.handles[k].position[i_later][2] > z0 + 0.05,
                "seed {seed}: no lift"
            );
        }
    }
    let mean = delays.iter().sum::<f64>() / delays.len() as f64;
    assert!((mean - 0.25).abs() < 0.06, "mean reaction delay {mean:.3}");
}
