//! The measurements behind the rows, one line per trial (`comanip stats
//! --trials FILE`).
//!
//! A row of the report is a median or a fraction over trials; to see which
//! trials make a row fail (which ones turn the tray past 60 degrees, which
//! conflicts have a second pulse and when it starts) a user needs the
//! trial's own numbers. Every session that changed the agent model wrote a
//! script over the Parquet files for this, with its own pulse finder that
//! disagreed with the report's; this table is the report's own
//! measurements ([`crate::measure_trial`]), so it agrees with the rows by
//! construction.
//!
//! One CSV line per trial, in the manifest's order, with the columns of
//! [`COLUMNS`]. An empty cell is a measurement the trial does not have (no
//! ground truth, no action phase, no concession); `inf` is a latency that
//! never came. The pulse list is `start-end:peak` per 5 N pulse (s, s, N),
//! separated by `;`.

use recording::{GoalConfig, Importance, TrialMeta};

use crate::{Error, Result, TrialMeasures};

/// The columns of the per-trial table, in order, with their meaning.
pub const COLUMNS: [(&str, &str); 33] = [
    ("id", "trial id"),
    ("class", "configuration class (the report's blocks)"),
    (
        "partner1",
        "partner 1's goal configuration: hard:<goal>, soft:<goal> or follower",
    ),
    ("partner2", "partner 2's goal configuration"),
    (
        "reached_goal",
        "goal (1-based) the tray was set down at; empty: none",
    ),
    ("timed_out", "the trial hit its time limit"),
    ("duration_s", "length of the recording, s"),
    ("beep_s", "beep time, s"),
    (
        "force_step_max_n",
        "largest per-sample horizontal force change while carried, N",
    ),
    (
        "force_rate_p99_n_s",
        "99th percentile of the horizontal force rate while carried, N/s",
    ),
    (
        "accel_peak_m_s2",
        "peak horizontal tray acceleration while carried, m/s^2",
    ),
    (
        "yaw_range_deg",
        "largest yaw departure from the start, degrees",
    ),
    ("yaw_rate_peak_rad_s", "peak yaw rate, rad/s"),
    (
        "stretch_median_n",
        "stretch while carried, median (the grasp baseline), N",
    ),
    (
        "stretch_peak_n",
        "largest stretch excursion from the baseline while carried, N",
    ),
    ("pulses_5n", "push-pull pulses above 5 N"),
    ("pulses_10n", "pulses above 10 N"),
    ("first_pulse_s", "duration of the first 5 N pulse, s"),
    (
        "pulses",
        "every 5 N pulse as start-end:peak (s, s, N), `;`-separated",
    ),
    ("idle_s", "idle span, beep to Algorithm 1's action phase, s"),
    (
        "idle_motion_m",
        "largest tray displacement in the idle span, m",
    ),
    (
        "idle_force_n",
        "largest hand force change in the idle span, N",
    ),
    ("reaction_s", "beep to the first reaction in the signals, s"),
    ("lift_s", "lift duration, s"),
    ("walk_onset_s", "beep to walk onset, s"),
    (
        "gait_hz",
        "step frequency, mean over the hands measured, Hz",
    ),
    (
        "first_concession_s",
        "truth: time of the first concession, s",
    ),
    (
        "negotiation_s",
        "truth: lift or beep to the first concession, s",
    ),
    (
        "first_round",
        "truth: resolved in the first round (a concession, no later 5 N pulse)",
    ),
    (
        "decided_once",
        "truth: no intent change starts after the first concession",
    ),
    (
        "latency_max_s",
        "truth: slowest intent change to force change, s (inf: never)",
    ),
    (
        "dragged_max_s",
        "truth: longest time dragged after a concession, s",
    ),
    (
        "stand_still_s",
        "truth: longest stand-still with a goal label, s",
    ),
];

fn config(g: &GoalConfig) -> String {
    match (g.importance, g.goal) {
        (Importance::Follower, _) => "follower".to_string(),
        (Importance::Hard, Some(n)) => format!("hard:{n}"),
        (Importance::Soft, Some(n)) => format!("soft:{n}"),
        (Importance::Hard, None) => "hard".to_string(),
        (Importance::Soft, None) => "soft".to_string(),
    }
}

/// A number with up to 4 decimals (`inf` for infinity, empty for none).
fn num(x: Option<f64>) -> String {
    match x {
        None => String::new(),
        Some(v) if v.is_infinite() => if v > 0.0 { "inf" } else { "-inf" }.to_string(),
        Some(v) if v.is_nan() => String::new(),
        Some(v) => {
            let s = format!("{v:.4}");
            let s = s.trim_end_matches('0').trim_end_matches('.');
            if s == "-0" {
                "0".to_string()
            } else {
                s.to_string()
            }
        }
    }
}

fn flag(b: Option<bool>) -> String {
    b.map_or_else(String::new, |b| b.to_string())
}

fn max(v: &[f64]) -> Option<f64> {
    v.iter().copied().reduce(f64::max)
}

/// One line's cells, in [`COLUMNS`] order.
fn cells(meta: &TrialMeta, m: &TrialMeasures) -> Vec<String> {
    let st = &m.stretch;
    let idle = m.idle.span;
    let gait: Vec<f64> = m.gait.iter().map(|g| g.freq).collect();
    let t = m.truth.as_ref();
    let pulses: Vec<String> = st
        .low
        .iter()
        .map(|p| {
            format!(
                "{}-{}:{}",
                num(Some(p.start)),
                num(Some(p.end)),
                num(Some(p.peak))
            )
        })
        .collect();
    vec![
        meta.id.clone(),
        m.class.name().to_string(),
        config(&meta.partners[0]),
        config(&meta.partners[1]),
        meta.outcome
            .reached_goal
            .map_or_else(String::new, |g| g.to_string()),
        meta.outcome.timed_out.to_string(),
        num(Some(meta.n_samples as f64 * m.dt)),
        num(Some(meta.beep_time)),
        num(m.force.step_max),
        num(m.force.rate_p99),
        num(m.force.accel_peak),
        num(Some(m.yaw_range_deg)),
        num(Some(m.yaw_rate)),
        num(st.median),
        num(st.peak),
        st.low.len().to_string(),
        st.high.len().to_string(),
        num(st.low.first().map(|p| p.duration(m.dt))),
        pulses.join(";"),
        num(idle.map(|i| i.duration)),
        num(idle.map(|i| i.motion)),
        num(idle.map(|i| i.force_change)),
        num(m.idle.reaction),
        num(m.idle.lift_duration),
        num(m.idle.walk_onset),
        num((!gait.is_empty()).then(|| gait.iter().sum::<f64>() / gait.len() as f64)),
        num(t.and_then(|t| t.first_concession)),
        num(t.and_then(|t| t.negotiation)),
        flag(t.map(|t| t.first_round)),
        flag(t.and_then(|t| t.decided_once)),
        num(t.and_then(|t| max(&t.latencies))),
        num(t.and_then(|t| max(&t.dragged))),
        num(t.map(|t| t.stand_still)),
    ]
}

/// The per-trial table of `measures` (measured from the trials `metas`, in
/// the same order) as CSV bytes with a header line.
///
/// # Errors
///
/// [`Error::BadTrial`] when `metas` and `measures` disagree (another count,
/// or a measure of another trial at the same position).
pub fn csv(metas: &[TrialMeta], measures: &[TrialMeasures]) -> Result<Vec<u8>> {
    if metas.len() != measures.len() {
        return Err(Error::BadTrial {
            trial: String::from("(dataset)"),
            message: format!(
                "{} trials in the manifest but {} measured",
                metas.len(),
                measures.len()
            ),
        });
    }
    // Writing into memory fails only on a record the writer refuses.
    let refused = |trial: &str, e: csv::Error| Error::BadTrial {
        trial: trial.to_string(),
        message: format!("cannot be written as CSV: {e}"),
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(COLUMNS.iter().map(|c| c.0))
        .map_err(|e| refused("(header)", e))?;
    for (meta, m) in metas.iter().zip(measures) {
        if meta.id != m.id {
            return Err(Error::BadTrial {
                trial: meta.id.clone(),
                message: format!("measured as trial `{}`", m.id),
            });
        }
        let row = cells(meta, m);
        debug_assert_eq!(row.len(), COLUMNS.len());
        w.write_record(&row).map_err(|e| refused(&meta.id, e))?;
    }
    w.into_inner()
        .map_err(|e| refused("(table)", e.into_error().into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_explicit() {
        assert_eq!(num(Some(1.5)), "1.5");
        assert_eq!(num(Some(2.0)), "2");
        assert_eq!(num(Some(0.123_456)), "0.1235");
        assert_eq!(num(Some(-0.000_01)), "0");
        assert_eq!(num(Some(f64::INFINITY)), "inf");
        assert_eq!(num(None), "");
        assert_eq!(num(Some(f64::NAN)), "");
    }

    #[test]
    fn goal_configurations_read_as_in_the_study() {
        assert_eq!(config(&GoalConfig::hard(2)), "hard:2");
        assert_eq!(
            config(&GoalConfig {
                importance: Importance::Follower,
                goal: None
            }),
            "follower"
        );
    }
}
