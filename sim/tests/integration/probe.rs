//! Runs a few dyads and prints what the recorded signals show (for tuning).
//! `PROBE_N=4 cargo test -p sim --test integration probe -- --ignored --nocapture`
use recording::{GoalConfig, Importance};
use sim::{run_trial, TrialSpec};
use std::time::Instant;

fn cfg(i: Importance, g: Option<usize>) -> GoalConfig {
    GoalConfig {
        importance: i,
        goal: g,
    }
}

#[test]
#[ignore = "diagnostic printout, not a check"]
fn probe() {
    let n: u64 = std::env::var("PROBE_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4);
    use Importance::*;
    let configs = [
        ("H1-H1", cfg(Hard, Some(1)), cfg(Hard, Some(1))),
        ("H2-S2", cfg(Hard, Some(2)), cfg(Soft, Some(2))),
        ("H1-H3", cfg(Hard, Some(1)), cfg(Hard, Some(3))),
        ("H1-S3", cfg(Hard, Some(1)), cfg(Soft, Some(3))),
        ("S3-H1", cfg(Soft, Some(3)), cfg(Hard, Some(1))),
        ("S1-S2", cfg(Soft, Some(1)), cfg(Soft, Some(2))),
        ("H2-F", cfg(Hard, Some(2)), cfg(Follower, None)),
        ("F-S1", cfg(Follower, None), cfg(Soft, Some(1))),
    ];
    for (name, a, b) in configs {
        for s in 0..n {
            let spec = TrialSpec::new(format!("{name}-{s}"), [a, b], 1000 + s);
            let t0 = Instant::now();
            let out = match run_trial(&spec) {
                Ok(o) => o,
                Err(e) => {
                    println!("{name} seed {s}: ERROR {e}");
                    continue;
                }
            };
            let el = t0.elapsed().as_secs_f64() * 1e3;
            let r = &out.recording;
            let stretch: Vec<f64> = (0..r.len())
                .map(|i| r.handles[1].force[i][1] - r.handles[0].force[i][1])
                .collect();
            let mut sorted = stretch.clone();
            sorted.sort_by(f64::total_cmp);
            let med = sorted[sorted.len() / 2];
            let peak = stretch.iter().map(|s| (s - med).abs()).fold(0.0, f64::max);
            let i_end = r.len() - 1;
            let fz: Vec<f64> = (0..2).map(|k| r.handles[k].force[i_end][2]).collect();
            let min_p: Vec<f64> = (0..2)
                .map(|k| {
                    (0..r.len())
                        .map(|i| {
                            let f = r.handles[k].force[i];
                            let v = r.handles[k].velocity[i];
                            f[0] * v[0] + f[1] * v[1] + f[2] * v[2]
                        })
                        .fold(0.0, f64::min)
                })
                .collect();
            println!(
                "{name} s{s}: T={:.2}s reached={:?} timeout={} conceded={:?} peak_stretch={:.1}N median={:.1} fz_end={:.1},{:.1} minP={:.2},{:.2} cpu={el:.1}ms",
                r.time[i_end], out.outcome.reached_goal, out.outcome.timed_out,
                out.outcome.conceded_at.map(|c| c.map(|x| (x * 100.0).round() / 100.0)),
                peak, med, fz[0], fz[1], min_p[0], min_p[1]
            );
        }
    }
}

#[test]
#[ignore = "diagnostic printout, not a check"]
fn probe_same_goal_stretch() {
    use recording::Phase;
    for (c, seed) in [
        (
            [
                cfg(Importance::Soft, Some(3)),
                cfg(Importance::Soft, Some(3)),
            ],
            208u64,
        ),
        (
            [
                cfg(Importance::Hard, Some(1)),
                cfg(Importance::Soft, Some(1)),
            ],
            207,
        ),
    ] {
        let spec = TrialSpec::new("p", c, seed);
        let out = run_trial(&spec).unwrap();
        let r = &out.recording;
        let s: Vec<f64> = (0..r.len())
            .map(|i| r.handles[1].force[i][1] - r.handles[0].force[i][1])
            .collect();
        let mut so = s.clone();
        so.sort_by(f64::total_cmp);
        let m = so[so.len() / 2];
        let (i, p) = s
            .iter()
            .enumerate()
            .map(|(i, v)| (i, (v - m).abs()))
            .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        let ph: [Phase; 2] = [out.truth.phase[0][i], out.truth.phase[1][i]];
        println!(
            "peak {p:.1} N at t={:.2} phases {ph:?} F1={:?} F2={:?} end T={:.2}",
            r.time[i],
            r.handles[0].force[i],
            r.handles[1].force[i],
            r.time[r.len() - 1]
        );
    }
}
