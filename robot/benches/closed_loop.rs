//! Cost of a closed-loop trial (person + robot with each controller) against
//! an open-loop (human-human) trial of the same spec: both simulate the same
//! 6 s (2 s pre-roll and the first 4 s of the recording, 6000 physics steps)
//! through `sim::TrialSim` and build the recording (`finish`), so the
//! comparison does not depend on when each dyad arrives. The recognizer
//! controller runs the online recognizer at 200 Hz inside the loop (a model
//! trained at start-up on 40 human-human trials of the default study).
//!
//! Measured (session 6, idle 2-core machine, criterion medians one after
//! the other, `cargo bench --workspace --bench closed_loop -- --warm-up-time
//! 2 --measurement-time 10`): open loop 25.6 ms; follower 23.6 ms (0.92x),
//! leader 22.5 ms (0.88x), recognizer 26.9 ms (1.05x, the recognizer at
//! 200 Hz inside the loop). The bound is 1.2x. The robot's side is
//! cheaper than a virtual person's, and the recognizer costs what it saves.
//!
//! Re-measured in session 10, with the `travel` controller and the
//! recognizer controller's checks against the tray's motion, four runs one
//! after the other (two with a build beside them, two idle): the
//! recognizer's ratio to open loop 1.08, 1.25, 1.15, 1.13 (median 1.14),
//! travel's 1.14, 1.21, 1.05, 0.88. This machine is noisy: open loop alone
//! ranged 21.4-25.5 ms over the runs, and the leader took 37.8 ms in one
//! idle run and 23.2-26.2 ms in the others.
//!
//! Session 11, with the recognizer controller's axial give, three runs one
//! after the other on an otherwise idle machine: open loop 36.3 / 25.3 /
//! 28.8 ms; ratios to it follower 1.11 / 0.88 / 0.89, leader 1.06 / 0.89 /
//! 0.83, travel 0.89 / 1.15 / 0.81, recognizer 0.75 / 0.99 / 0.80 (median
//! 0.80). The give costs a few flops per control step; the spread is the
//! machine's.
use criterion::{criterion_group, criterion_main, Criterion};
use recording::GoalConfig;
use robot::closed_loop::build_controller;
use robot::{ControllerSpec, Robot, RobotParams};
use sim::{HandDriver, TrialSim, TrialSpec};

const STEPS: usize = 6000;

fn open_loop(spec: &TrialSpec) -> usize {
    let mut p0 = sim::build_partner(spec, 0).unwrap();
    let mut p1 = sim::build_partner(spec, 1).unwrap();
    let mut t = TrialSim::new(spec).unwrap();
    let mut d: [&mut dyn HandDriver; 2] = [&mut p0, &mut p1];
    t.step_n(STEPS, &mut d).unwrap();
    t.finish(&d).unwrap().recording.len()
}

fn closed_loop(
    spec: &TrialSpec,
    cs: &ControllerSpec,
    pipe: Option<&recognizer::Pipeline<recognizer::classifiers::AnyModel>>,
) -> usize {
    let p = RobotParams::default();
    let mut person = sim::build_partner(spec, 0).unwrap();
    let c = build_controller(cs, spec, &p, pipe).unwrap();
    let mut r = Robot::new(p, sim::trial_context(spec), c, 1).unwrap();
    let mut t = TrialSim::new(spec).unwrap();
    let mut d: [&mut dyn HandDriver; 2] = [&mut person, &mut r];
    t.step_n(STEPS, &mut d).unwrap();
    t.finish(&d).unwrap().recording.len()
}

fn bench(c: &mut Criterion) {
    let study = scenarios::Study::default_study();
    let pipe = robot::model::train_on_human_trials(&study.trial_specs(Some(40)), 1).unwrap();
    let spec = TrialSpec::new("bench", [GoalConfig::hard(1), GoalConfig::soft(3)], 7);
    c.bench_function("open_loop_6s", |b| {
        b.iter(|| open_loop(std::hint::black_box(&spec)))
    });
    for name in ["follower", "leader", "travel", "recognizer"] {
        let cs = ControllerSpec::parse(name).unwrap();
        c.bench_function(&format!("closed_loop_{name}_6s"), |b| {
            b.iter(|| closed_loop(std::hint::black_box(&spec), &cs, Some(&pipe)))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
