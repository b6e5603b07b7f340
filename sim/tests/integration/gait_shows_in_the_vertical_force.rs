//! The vertical handle force has a spectral peak at the partner's step
//! frequency while walking, and none at rest.
use super::common::*;

fn peak_ratio(x: &[f64], fs: f64, f_step: f64) -> (f64, f64) {
    let spec = periodogram(x, fs, 6.0, 0.05);
    let band: Vec<&(f64, f64)> = spec
        .iter()
        .filter(|(f, _)| *f >= 1.0 && *f <= 6.0)
        .collect();
    let (f_peak, _) = band
        .iter()
        .copied()
        .fold((0.0, -1.0), |a, &(f, p)| if p > a.1 { (f, p) } else { a });
    let at = band
        .iter()
        .filter(|(f, _)| (f - f_step).abs() <= 0.15)
        .map(|(_, p)| *p)
        .fold(0.0, f64::max);
    let mut ps: Vec<f64> = band.iter().map(|(_, p)| *p).collect();
    ps.sort_by(f64::total_cmp);
    (at / ps[ps.len() / 2], f_peak)
}

#[test]
fn step_frequency_peak_while_walking_not_at_rest() {
    for seed in 0..3u64 {
        let mut s = spec(&format!("gait-{seed}"), [hard(2), hard(2)], 400 + seed);
        s.goals = sim::goals_at(4.5, &[-40.0, 0.0, 40.0]);
        s.beep_time = 3.0;
        s.gait_lock_probability = 0.0;
        s.max_duration = 20.0;
        let out = run(&s);
        let r = &out.recording;
        let fs = r.sample_rate_hz;
        for k in 0..2 {
            let f_step = s.traits[k].step_frequency;
            let speed = handle_speed(r, k);
            let walking: Vec<usize> = (0..r.len()).filter(|&i| speed[i] > 0.5).collect();
            assert!(
                walking.len() as f64 / fs > 2.5,
                "seed {seed}: too little walking"
            );
            let (w0, w1) = (walking[0], *walking.last().unwrap());
            let fz: Vec<f64> = r.handles[k].force[w0..w1].iter().map(|f| f[2]).collect();
            // The cadence rises with walking speed as sqrt(v / v_ref)
            // (constant walk ratio): the expected peak at the median
            // walking speed of the handle.
            let v_med = super::common::median(&speed[w0..w1]);
            let f_step = f_step
                * (v_med / s.traits[k].gait_reference_speed)
                    .clamp(0.4, 1.6)
                    .sqrt();
            let (ratio, f_peak) = peak_ratio(&fz, fs, f_step);
            assert!(
                ratio > 20.0,
                "seed {seed} partner {}: walking peak ratio {ratio:.1}",
                k + 1
            );
            assert!(
                (f_peak - f_step).abs() <= 0.15,
                "seed {seed}: peak at {f_peak} Hz, step {f_step} Hz"
            );
            // At rest on the table before the beep (same length of signal).
            let n = (w1 - w0).min(r.index_at(s.beep_time) - 10);
            let rest: Vec<f64> = r.handles[k].force[10..10 + n]
                .iter()
                .map(|f| f[2])
                .collect();
            let (ratio_rest, _) = peak_ratio(&rest, fs, f_step);
            assert!(
                ratio_rest < 8.0,
                "seed {seed} partner {}: rest peak ratio {ratio_rest:.1}",
                k + 1
            );
        }
    }
}
