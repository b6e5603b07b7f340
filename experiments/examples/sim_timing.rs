//! Times one simulated trial (hard g1 vs soft g3): `cargo run -p experiments --example sim_timing`.
use recording::GoalConfig;
fn main() {
    let spec = sim::TrialSpec::new("t0", [GoalConfig::hard(1), GoalConfig::soft(3)], 7);
    let t = std::time::Instant::now();
    let out = sim::run_trial(&spec).expect("trial runs");
    println!(
        "{} samples ({:.1} s simulated) in {:.3} s; reached {:?}",
        out.recording.len(),
        out.recording.len() as f64 / out.recording.sample_rate_hz,
        t.elapsed().as_secs_f64(),
        out.outcome.reached_goal
    );
}
