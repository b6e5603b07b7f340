//! Every bad study file gets one error line naming the file, the key, the
//! line and what was expected.

use scenarios::{Study, QUICK_TOML};

fn err(text: &str) -> String {
    Study::from_toml(text, "bad.toml").unwrap_err().to_string()
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

fn replace(from: &str, to: &str) -> String {
    assert!(QUICK_TOML.contains(from), "{from}");
    QUICK_TOML.replacen(from, to, 1)
}

#[test]
fn unknown_key_is_named_with_its_line() {
    let t = replace(
        "arrival_radius = 0.15",
        "arrival_radius = 0.15\narival_radius = 0.2",
    );
    let e = err(&t);
    let line = line_of(&t, "arival_radius");
    assert!(e.starts_with(&format!("bad.toml:{line}:")), "{e}");
    assert!(e.contains("arival_radius"), "{e}");
    assert!(e.contains("expected"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

#[test]
fn unknown_top_level_table_and_trait_are_named() {
    let t = format!("{QUICK_TOML}\n[weather]\nrain = 1.0\n");
    let e = err(&t);
    assert!(
        e.contains("weather") && e.contains(&format!(":{}:", line_of(&t, "[weather]"))),
        "{e}"
    );
    let t = replace("peak_speed = {", "peek_speed = {");
    let e = err(&t);
    assert!(
        e.contains("traits.peek_speed") && e.contains("unknown trait"),
        "{e}"
    );
    assert!(
        e.contains(&format!("bad.toml:{}:", line_of(&t, "peek_speed"))),
        "{e}"
    );
    assert!(e.contains("peak_speed"), "lists the valid names: {e}");
}

#[test]
fn unknown_key_inside_a_sim_table_is_named() {
    let t = replace(
        "mocap_sigma = 7.5e-5",
        "mocap_sigma = 7.5e-5\nmocap_noise = 1.0",
    );
    let e = err(&t);
    assert!(e.contains("mocap_noise"), "{e}");
    assert!(
        e.contains(&format!("bad.toml:{}:", line_of(&t, "mocap_noise"))),
        "{e}"
    );
}

#[test]
fn out_of_range_value_is_named_with_its_line() {
    let t = replace("max_duration = 20.0", "max_duration = -3.0");
    let e = err(&t);
    let line = line_of(&t, "max_duration");
    assert!(e.starts_with(&format!("bad.toml:{line}:")), "{e}");
    assert!(
        e.contains("`timing.max_duration`") && e.contains("-3") && e.contains("expected"),
        "{e}"
    );

    let t = replace(
        "gait_lock_probability = 0.55",
        "gait_lock_probability = 1.7",
    );
    let e = err(&t);
    assert!(
        e.contains("`variability.gait_lock_probability`") && e.contains("0 ..= 1"),
        "{e}"
    );
    assert!(
        e.contains(&format!(":{}:", line_of(&t, "gait_lock_probability"))),
        "{e}"
    );

    let t = replace("dyads = 12", "dyads = 0");
    let e = err(&t);
    assert!(
        e.contains("`dyads`") && e.contains(&format!(":{}:", line_of(&t, "dyads = 0"))),
        "{e}"
    );

    let t = replace(
        "angles_deg = [-40.0, 0.0, 40.0]",
        "angles_deg = [-40.0, 0.0, 140.0]",
    );
    let e = err(&t);
    assert!(
        e.contains("`goals.angles_deg[2]`") && e.contains("140"),
        "{e}"
    );
}

#[test]
fn out_of_range_in_sim_tables_is_named() {
    let t = replace("tray_mass = 2.1", "tray_mass = -2.1");
    let e = err(&t);
    assert!(e.contains("rig.tray_mass"), "{e}");
    assert!(
        e.contains(&format!(":{}:", line_of(&t, "tray_mass"))),
        "{e}"
    );
}

#[test]
fn unbounded_or_bad_trait_distribution_is_refused() {
    let t = replace(
        "peak_speed = { uniform = [0.6, 1.0] }",
        "peak_speed = { normal = [0.8, 0.5] }",
    );
    let e = err(&t);
    assert!(
        e.contains("traits.peak_speed") && e.contains("min/max"),
        "{e}"
    );
    let t = replace(
        "peak_speed = { uniform = [0.6, 1.0] }",
        "peak_speed = { uniform = [1.0, 0.6] }",
    );
    let e = err(&t);
    assert!(
        e.contains("traits.peak_speed") && e.contains("lo <= hi"),
        "{e}"
    );
    let t = replace(
        "peak_speed = { uniform = [0.6, 1.0] }",
        "peak_speed = { gauss = [0.6, 1.0] }",
    );
    let e = err(&t);
    assert!(
        e.contains("gauss") && e.contains(&format!(":{}:", line_of(&t, "gauss"))),
        "{e}"
    );
}

#[test]
fn wrong_type_is_named_with_its_line() {
    let t = replace("max_duration = 20.0", "max_duration = \"long\"");
    let e = err(&t);
    let line = line_of(&t, "max_duration");
    assert!(e.starts_with(&format!("bad.toml:{line}:")), "{e}");
    assert!(e.contains("timing.max_duration"), "{e}");
    assert!(e.contains("string") && e.contains("expected"), "{e}");

    let t = replace("interactions = 150", "interactions = 6.5");
    let e = err(&t);
    assert!(
        e.contains("interactions") && e.contains(&format!(":{}:", line_of(&t, "interactions ="))),
        "{e}"
    );

    let t = replace("seed = 2023", "seed = -1");
    let e = err(&t);
    assert!(e.contains("seed"), "{e}");
}

#[test]
fn missing_key_and_syntax_error() {
    let t = replace("interactions = 150\n", "");
    let e = err(&t);
    assert!(e.contains("interactions") && e.contains("missing"), "{e}");
    let t = replace("seed = 2023", "seed = = 2023");
    let e = err(&t);
    assert!(
        e.starts_with(&format!("bad.toml:{}:", line_of(&t, "seed = ="))),
        "{e}"
    );
}

#[test]
fn missing_file_names_it() {
    let e = Study::from_file("/nonexistent/study.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("/nonexistent/study.toml"), "{e}");
}
