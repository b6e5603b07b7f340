//! Times one default trial (paper layout, hard g1 vs soft g3 conflict, and a
//! same-goal dyad), physics at 1 kHz, log at 200 Hz.
use criterion::{criterion_group, criterion_main, Criterion};
use recording::{GoalConfig, Importance};
use sim::{run_trial, TrialSpec};

fn bench(c: &mut Criterion) {
    let hard = |g| GoalConfig {
        importance: Importance::Hard,
        goal: Some(g),
    };
    let soft = |g| GoalConfig {
        importance: Importance::Soft,
        goal: Some(g),
    };
    let conflict = TrialSpec::new("bench-conflict", [hard(1), soft(3)], 7);
    let same = TrialSpec::new("bench-same", [hard(2), soft(2)], 7);
    let simulated = run_trial(&conflict).map(|o| o.recording.time.last().copied().unwrap_or(0.0));
    eprintln!("conflict trial simulates {simulated:?} s");
    c.bench_function("trial_conflict_h1_s3", |b| {
        b.iter(|| run_trial(std::hint::black_box(&conflict)).unwrap())
    });
    c.bench_function("trial_same_goal_h2_s2", |b| {
        b.iter(|| run_trial(std::hint::black_box(&same)).unwrap())
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
