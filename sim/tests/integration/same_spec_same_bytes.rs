//! Determinism: the same spec gives bit-identical output, on any thread.
use super::common::*;

fn fingerprint(out: &sim::TrialOutput) -> Vec<u64> {
    let r = &out.recording;
    let mut v = Vec::new();
    for h in &r.handles {
        for s in h.force.iter().chain(&h.position).chain(&h.velocity) {
            v.extend(s.iter().map(|x| x.to_bits()));
        }
    }
    v
}

#[test]
fn same_spec_same_bits_across_threads() {
    let s = spec("det", [hard(1), soft(3)], 900);
    let a = run(&s);
    let s2 = s.clone();
    let b = std::thread::spawn(move || run(&s2)).join().unwrap();
    assert_eq!(fingerprint(&a), fingerprint(&b));
    assert_eq!(a.truth, b.truth);
    assert_eq!(a.outcome, b.outcome);
    let mut s3 = s.clone();
    s3.seed += 1;
    let c = run(&s3);
    assert_ne!(fingerprint(&a), fingerprint(&c));
}
