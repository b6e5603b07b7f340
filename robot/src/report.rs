//! The closed-loop report: per controller and person class, with the
//! human-human dyads of the same trials beside them, and the issue's
//! targets checked with numbers.

use recording::Importance;
use serde::{Deserialize, Serialize};

use crate::closed_loop::{Relation, TrialMeasures};

/// Aggregates of one group of trials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupRow {
    /// `human-human` or the controller's name.
    pub source: String,
    /// The person's class (`hard`, `soft`, `follower`, `any`).
    pub person: String,
    /// The human-human relation of the group (`all` for robot rows).
    pub relation: String,
    /// Trials.
    pub n: usize,
    /// Share that reached the person's goal (a follower person: any goal).
    pub success_rate: f64,
    /// Share that hit the time limit.
    pub timeout_rate: f64,
    /// Median beep-to-arrival of the successful trials, s.
    pub time_to_goal: Option<f64>,
    /// Median peak stretch, N.
    pub peak_stretch: Option<f64>,
    /// Median mean stretch excursion, N.
    pub mean_stretch: Option<f64>,
    /// Mean push-pull rounds (stretch pulses above 5 N).
    pub rounds: f64,
    /// Median positive work of the person, J.
    pub person_work: Option<f64>,
    /// Median negative work of the person, J.
    pub person_negative_work: Option<f64>,
    /// Median energy into partner 2's side, J.
    pub energy_into_partner: Option<f64>,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// Aggregates `trials` into one row.
#[must_use]
pub fn aggregate(
    source: &str,
    person: &str,
    relation: &str,
    trials: &[&TrialMeasures],
) -> GroupRow {
    let n = trials.len();
    let share = |f: &dyn Fn(&TrialMeasures) -> bool| {
        if n == 0 {
            0.0
        } else {
            trials.iter().filter(|t| f(t)).count() as f64 / n as f64
        }
    };
    let med = |f: &dyn Fn(&TrialMeasures) -> Option<f64>| {
        median(trials.iter().filter_map(|t| f(t)).collect())
    };
    GroupRow {
        source: source.into(),
        person: person.into(),
        relation: relation.into(),
        n,
        success_rate: share(&|t| t.success),
        timeout_rate: share(&|t| t.timed_out),
        time_to_goal: med(&|t| if t.success { t.time_to_goal } else { None }),
        peak_stretch: med(&|t| t.peak_stretch),
        mean_stretch: med(&|t| t.mean_stretch),
        rounds: if n == 0 {
            0.0
        } else {
            trials.iter().map(|t| t.rounds as f64).sum::<f64>() / n as f64
        },
        person_work: med(&|t| Some(t.person_work)),
        person_negative_work: med(&|t| Some(t.person_negative_work)),
        energy_into_partner: med(&|t| Some(t.energy_into_partner)),
    }
}

/// The name of a person class.
#[must_use]
pub fn class_name(i: Importance) -> &'static str {
    match i {
        Importance::Hard => "hard",
        Importance::Soft => "soft",
        Importance::Follower => "follower",
    }
}

const CLASSES: [Importance; 3] = [Importance::Hard, Importance::Soft, Importance::Follower];

/// One of the targets, checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Target {
    /// The controller it was checked on.
    pub controller: String,
    /// What is checked.
    pub what: String,
    /// The measured value.
    pub value: Option<f64>,
    /// The bound it is compared with.
    pub bound: Option<f64>,
    /// How the bound is derived.
    pub bound_from: String,
    /// `true` when met.
    pub met: bool,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The study's name.
    pub study: String,
    /// The study's seed.
    pub seed: u64,
    /// Trials per controller.
    pub trials: usize,
    /// The group rows: robot rows per controller and person class, then the
    /// human-human rows.
    pub rows: Vec<GroupRow>,
    /// The targets per controller.
    pub targets: Vec<Target>,
    /// Largest wrist force and reference speed per controller `(name, N, m/s)`.
    pub limits: Vec<(String, f64, f64)>,
}

impl Report {
    /// Builds the report from the human-human measures and each
    /// controller's.
    #[must_use]
    pub fn build(
        study: &str,
        seed: u64,
        human: &[TrialMeasures],
        robot: &[(String, Vec<TrialMeasures>)],
        limits: Vec<(String, f64, f64)>,
    ) -> Report {
        let mut rows = Vec::new();
        for (name, ms) in robot {
            for c in CLASSES {
                let g: Vec<&TrialMeasures> = ms.iter().filter(|t| t.person == c).collect();
                rows.push(aggregate(name, class_name(c), "all", &g));
            }
        }
        let hh = "human-human";
        for c in CLASSES {
            let all: Vec<&TrialMeasures> = human.iter().filter(|t| t.person == c).collect();
            for r in [
                Relation::SameGoal,
                Relation::DifferentGoals,
                Relation::WithFollower,
            ] {
                let g: Vec<&TrialMeasures> =
                    all.iter().copied().filter(|t| t.relation == r).collect();
                if !g.is_empty() {
                    rows.push(aggregate(hh, class_name(c), r.name(), &g));
                }
            }
            rows.push(aggregate(hh, class_name(c), "all", &all));
        }
        let same: Vec<&TrialMeasures> = human
            .iter()
            .filter(|t| t.relation == Relation::SameGoal)
            .collect();
        rows.push(aggregate(hh, "any", Relation::SameGoal.name(), &same));

        let find = |src: &str, person: &str, rel: &str| {
            rows.iter()
                .find(|r| r.source == src && r.person == person && r.relation == rel)
                .cloned()
        };
        let hh_hard_same = find(hh, "hard", Relation::SameGoal.name());
        let hh_same = find(hh, "any", Relation::SameGoal.name());
        let hh_soft_conflict = find(hh, "soft", Relation::DifferentGoals.name());
        let hh_follower = find(hh, "follower", Relation::WithFollower.name());
        let follower_hard = find("follower", "hard", "all");
        let mut targets = Vec::new();
        for (name, _) in robot {
            let hard = find(name, "hard", "all");
            let soft = find(name, "soft", "all");
            let fol = find(name, "follower", "all");
            let t = |what: &str, value: Option<f64>, bound: Option<f64>, from: &str, le: bool| {
                let met = match (value, bound) {
                    (Some(v), Some(b)) => {
                        if le {
                            v <= b
                        } else {
                            v >= b
                        }
                    }
                    _ => false,
                };
                Target {
                    controller: name.clone(),
                    what: what.into(),
                    value,
                    bound,
                    bound_from: from.into(),
                    met,
                }
            };
            targets.push(t(
                "hard person: share reaching the person's goal >=",
                hard.as_ref().map(|r| r.success_rate),
                Some(0.95),
                "the issue: 95 %",
                false,
            ));
            targets.push(t(
                "hard person: median time to goal (s) <=",
                hard.as_ref().and_then(|r| r.time_to_goal),
                hh_hard_same
                    .as_ref()
                    .and_then(|r| r.time_to_goal)
                    .map(|v| 1.2 * v),
                "1.2 x human-human hard person, same goal",
                true,
            ));
            targets.push(t(
                "hard person: median person work (J) <=",
                hard.as_ref().and_then(|r| r.person_work),
                follower_hard
                    .as_ref()
                    .and_then(|r| r.person_work)
                    .map(|v| 0.5 * v),
                "0.5 x the follower controller's, hard person",
                true,
            ));
            targets.push(t(
                "follower person: median peak stretch (N) <=",
                fol.as_ref().and_then(|r| r.peak_stretch),
                hh_same.as_ref().and_then(|r| r.peak_stretch),
                "human-human same-goal dyads",
                true,
            ));
            // The same bound against the honest reference: a follower person
            // has no goal and infers it from the motion, so it lags and is
            // dragged whoever leads it, while both partners of a same-goal
            // dyad know the goal from the beep (default study: 6.59 N for
            // follower people led by a human against 3.20 N for same-goal
            // dyads). The reference is the same people led by a human.
            targets.push(t(
                "follower person: median peak stretch (N) <=",
                fol.as_ref().and_then(|r| r.peak_stretch),
                hh_follower.as_ref().and_then(|r| r.peak_stretch),
                "human-human follower person (a human leads)",
                true,
            ));
            targets.push(t(
                "soft person: median peak stretch (N) <=",
                soft.as_ref().and_then(|r| r.peak_stretch),
                hh_soft_conflict.as_ref().and_then(|r| r.peak_stretch),
                "human-human soft person, different goals",
                true,
            ));
        }
        Report {
            study: study.into(),
            seed,
            trials: human.len(),
            rows,
            targets,
            limits,
        }
    }

    /// The report as Markdown (tables).
    #[must_use]
    pub fn markdown(&self) -> String {
        let f = |v: Option<f64>, d: usize| v.map_or("-".to_string(), |x| format!("{x:.d$}"));
        let mut s = format!(
            "# Closed loop: robot partner vs the study's people\n\nStudy `{}`, seed {}, {} trials per controller; \
             the person is partner 1 of each trial, the robot partner 2. Human-human rows: the same trials \
             with the study's second person.\n\n",
            self.study, self.seed, self.trials
        );
        s.push_str(
            "| source | person | relation | n | success | timeout | time to goal s | peak stretch N | mean stretch N | rounds | person work J | person neg. work J | energy into partner 2 J |\n\
             |---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for r in &self.rows {
            s.push_str(&format!(
                "| {} | {} | {} | {} | {:.1} % | {:.1} % | {} | {} | {} | {:.2} | {} | {} | {} |\n",
                r.source,
                r.person,
                r.relation,
                r.n,
                100.0 * r.success_rate,
                100.0 * r.timeout_rate,
                f(r.time_to_goal, 2),
                f(r.peak_stretch, 1),
                f(r.mean_stretch, 2),
                r.rounds,
                f(r.person_work, 2),
                f(r.person_negative_work, 2),
                f(r.energy_into_partner, 2),
            ));
        }
        s.push_str("\n## The issue's targets\n\n| controller | target | value | bound | bound from | met |\n|---|---|---:|---:|---|---|\n");
        for t in &self.targets {
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} |\n",
                t.controller,
                t.what,
                f(t.value, 3),
                f(t.bound, 3),
                t.bound_from,
                if t.met { "yes" } else { "**no**" }
            ));
        }
        s.push_str("\n## Limits\n\n| controller | largest wrist force N | largest reference speed m/s |\n|---|---:|---:|\n");
        for (n, fmax, v) in &self.limits {
            s.push_str(&format!("| {n} | {fmax:.1} | {v:.3} |\n"));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tm(
        person: Importance,
        relation: Relation,
        success: bool,
        ttg: f64,
        peak: f64,
        work: f64,
    ) -> TrialMeasures {
        TrialMeasures {
            id: "t".into(),
            person,
            relation,
            person_goal: Some(1),
            reached: success.then_some(1),
            success,
            timed_out: !success,
            time_to_goal: success.then_some(ttg),
            peak_stretch: Some(peak),
            mean_stretch: Some(peak / 3.0),
            rounds: 1,
            person_work: work,
            person_negative_work: 0.0,
            energy_into_partner: work / 2.0,
        }
    }

    #[test]
    fn aggregates_and_targets_use_the_right_groups() {
        use Importance::*;
        let human = vec![
            tm(Hard, Relation::SameGoal, true, 5.0, 4.0, 3.0),
            tm(Hard, Relation::SameGoal, true, 7.0, 6.0, 3.0),
            tm(Soft, Relation::DifferentGoals, true, 9.0, 20.0, 3.0),
            tm(Follower, Relation::WithFollower, true, 6.0, 3.0, 1.0),
        ];
        let fol = vec![tm(Hard, Relation::SameGoal, true, 8.0, 5.0, 10.0)];
        let rec = vec![
            tm(Hard, Relation::SameGoal, true, 7.0, 5.0, 4.0),
            tm(Hard, Relation::DifferentGoals, false, 0.0, 5.0, 6.0),
            tm(Soft, Relation::DifferentGoals, true, 7.0, 10.0, 4.0),
        ];
        let r = Report::build(
            "s",
            1,
            &human,
            &[("follower".into(), fol), ("recognizer".into(), rec)],
            vec![],
        );
        let row = r
            .rows
            .iter()
            .find(|r| r.source == "recognizer" && r.person == "hard")
            .unwrap();
        assert_eq!(row.n, 2);
        assert!((row.success_rate - 0.5).abs() < 1e-12);
        assert_eq!(row.time_to_goal, Some(7.0));
        assert_eq!(row.person_work, Some(5.0));
        let tg: Vec<&Target> = r
            .targets
            .iter()
            .filter(|t| t.controller == "recognizer")
            .collect();
        // Success 0.5 < 0.95.
        assert!(!tg[0].met);
        // Time to goal 7 <= 1.2 x median(5, 7) = 7.2.
        assert!((tg[1].bound.unwrap() - 7.2).abs() < 1e-12);
        assert!(tg[1].met);
        // Work 5 <= 0.5 x 10.
        assert!(tg[2].met);
        // No follower person in the robot trials: not met (no value), against
        // either reference.
        assert!(!tg[3].met && tg[3].value.is_none());
        assert!(!tg[4].met && tg[4].value.is_none());
        // Soft: 10 <= 20.
        assert!(tg[5].met);
        assert!(r.markdown().contains("| recognizer | hard | all | 2 |"));
    }
}
