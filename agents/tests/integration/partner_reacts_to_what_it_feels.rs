//! A partner driven without the physics engine: its handle either held fixed
//! (a wall: an immovable partner) or moved by a light point mass. Shows that
//! its decisions come from what it feels: a soft partner pushing a wall
//! concedes, a hard one pulses and holds out longer, a follower follows.
use agents::{Partner, PartnerTraits, Sensation, TrialContext};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use recording::{GoalConfig, Importance, Label, Phase};

fn ctx() -> TrialContext {
    TrialContext {
        goals: vec![[1.84, -1.54], [2.4, 0.0], [1.84, 1.54]],
        beep_time: 0.5,
        arrival_radius: 0.15,
        gait_scale: 1.0,
        grasp_drift_scale: 1.0,
        dt: 0.001,
        handle_to_centre: 0.33,
        lift_cue: None,
    }
}

fn partner(importance: Importance, goal: Option<usize>, seed: u64) -> Partner {
    Partner::new(
        &PartnerTraits::default(),
        GoalConfig { importance, goal },
        ctx(),
        ChaCha8Rng::seed_from_u64(seed),
    )
    .unwrap()
}

/// The sensation at `time` of a handle at `h` moving with `v`, the tray
/// level with its long axis along +y.
fn sensation(time: f64, h: Vector3<f64>, v: Vector3<f64>) -> Sensation {
    Sensation {
        time,
        handle_position: h,
        handle_velocity: v,
        tray_axis: Vector3::y(),
        tray_up: Vector3::z(),
        tray_angular_velocity: Vector3::zeros(),
    }
}

/// Runs with the handle on a light point mass that an opposing partner pulls
/// with a steady 15 N toward g3 (left front) from t = 1 s; the partner's own
/// force acts on the same mass. Returns (the mass's mean velocity toward
/// g1 over 1.5-2.5 s, partner): how hard the partner holds out for g1.
fn against_a_pull(mut p: Partner, secs: f64) -> (f64, Partner) {
    let dir = Vector3::new(1.84, 1.54, 0.0).normalize();
    let (mut h, mut v) = (Vector3::new(0.0, -0.33, 0.78), Vector3::zeros());
    let toward_g1 = Vector3::new(1.84, -1.54, 0.0).normalize();
    let (mut held, mut n_held) = (0.0, 0);
    for i in 0..(secs / 0.001) as usize {
        let time = i as f64 * 0.001;
        let a = p.step(&sensation(time, h, v));
        // After the first half second of the pull (its onset transient is
        // the same for everyone), for a second.
        if time > 1.5 && time <= 2.5 {
            held += v.dot(&toward_g1);
            n_held += 1;
        }
        let pull = if time > 1.0 {
            dir * 15.0
        } else {
            Vector3::zeros()
        };
        let mut f = a.force + pull;
        f.z = 0.0;
        // the opposing partner's own impedance (damping) on the mass
        f -= v * 20.0;
        v += f / 1.05 * 0.001;
        h += v * 0.001;
    }
    (held / f64::from(n_held.max(1)), p)
}

#[test]
fn soft_partner_concedes_to_a_steady_pull_and_adopts_another_goal() {
    let (_, p) = against_a_pull(partner(Importance::Soft, Some(1), 1), 6.0);
    let tc = p
        .first_concession()
        .expect("a soft partner pulled elsewhere concedes");
    assert!(tc > 1.0 && tc < 5.0, "conceded at {tc}");
    assert_ne!(
        p.intent(),
        Label::goal(1),
        "adopted goal must not be its own"
    );
}

#[test]
fn hard_partner_holds_out_longer_and_pulses() {
    let (f_soft, soft) = against_a_pull(partner(Importance::Soft, Some(1), 2), 6.0);
    let (f_hard, hard) = against_a_pull(partner(Importance::Hard, Some(1), 2), 6.0);
    let ts = soft.first_concession().unwrap();
    match hard.first_concession() {
        None => {}
        // Urgency shortens every stalemate, the hard partner's too; it
        // still holds out clearly longer.
        Some(th) => assert!(th > ts + 0.5, "hard {th} vs soft {ts}"),
    }
    // The hard partner stiffens and pulses: the light mass goes less the
    // pull's way (more toward g1) than with the soft one.
    assert!(
        f_hard > f_soft + 0.05,
        "held toward g1: hard {f_hard:.3} m/s vs soft {f_soft:.3} m/s"
    );
}

#[test]
fn follower_moves_along_the_felt_pull_and_infers_the_goal() {
    let mut p = partner(Importance::Follower, None, 3);
    // A point mass at the handle, pulled by a constant 8 N toward g3 (left
    // front) plus the partner's own force.
    let dir = Vector3::new(1.84, 1.54, 0.0).normalize();
    let (mut h, mut v) = (Vector3::new(0.0, -0.33, 0.78), Vector3::zeros());
    let m = 1.05;
    for i in 0..4000 {
        let time = i as f64 * 0.001;
        let a = p.step(&sensation(time, h, v));
        let pull = if time > 1.5 {
            dir * 8.0
        } else {
            Vector3::zeros()
        };
        let mut f = a.force + pull;
        f.z = 0.0; // vertical held by the "other hand"
        v += f / m * 0.001;
        h += v * 0.001;
        if time < 0.5 {
            assert_eq!(p.phase(), Phase::Rest);
            assert_eq!(p.intent(), Label::IDLE);
        }
    }
    // Alone on a point mass (no partner moving the other end), walking past
    // its own handle toward the pull's side is bounded by the stance reach,
    // so the motion bends toward straight ahead: it infers a goal on the
    // pull's side (g3, or g2 straight ahead), never the opposite one.
    assert!(
        [Label::goal(2), Label::goal(3)].contains(&p.intent()),
        "intent {:?}",
        p.intent()
    );
    // It moves along the pull (within 30 degrees of it).
    let cos = v.dot(&dir) / v.norm();
    assert!(
        v.dot(&dir) > 0.15 && cos > 30f64.to_radians().cos(),
        "the follower lets itself be led: v = {v:?}"
    );
}

#[test]
fn same_seed_same_behaviour() {
    let (fa, a) = against_a_pull(partner(Importance::Soft, Some(2), 9), 3.0);
    let (fb, b) = against_a_pull(partner(Importance::Soft, Some(2), 9), 3.0);
    assert_eq!(fa.to_bits(), fb.to_bits());
    assert_eq!(a.first_concession(), b.first_concession());
    assert_eq!(a.onset_time(), b.onset_time());
}
