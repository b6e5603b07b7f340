//! Every bad study file gets one error line naming the file, the key, the
//! line and what was expected.

use scenarios::study::ICMI23_TOML;
use scenarios::Study;

fn err(text: &str) -> String {
    Study::from_toml(text, "bad.toml").unwrap_err().to_string()
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

/// Asserts that the default study with `from` replaced by `to` is refused
/// with an error holding every one of `needles`.
fn refused(from: &str, to: &str, needles: &[&str]) {
    let e = err(&replace(from, to));
    for n in needles {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
}

/// The default study (a complete file: no `base`) with one edit.
fn replace(from: &str, to: &str) -> String {
    assert!(ICMI23_TOML.contains(from), "{from}");
    ICMI23_TOML.replacen(from, to, 1)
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
    let t = format!("{ICMI23_TOML}\n[weather]\nrain = 1.0\n");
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

    let t = replace("dyads = 24", "dyads = 0");
    let e = err(&t);
    assert!(
        e.contains("`dyads`") && e.contains(&format!(":{}:", line_of(&t, "dyads = 0"))),
        "{e}"
    );

    refused(
        "angles_deg = [-40.0, 0.0, 40.0]",
        "angles_deg = [-40.0, 0.0, 190.0]",
        &["`goals.angles_deg[2]`", "190", "-180 ..= 180"],
    );
    // Goals 4 degrees apart across the ±180 seam are too close.
    let t = replace(
        "angles_deg = [-40.0, 0.0, 40.0]",
        "angles_deg = [-178.0, 0.0, 178.0]",
    );
    assert!(err(&t).contains("closer than 5 degrees"), "{}", err(&t));
}

#[test]
fn bad_start_and_goal_positions_are_named() {
    refused(
        "[goals]",
        "[start]\nheading_deg = 135.0\n\n[goals]",
        &["start.heading_deg", "80"],
    );
    refused(
        "[goals]",
        "[start]\nposition = [1.0]\n\n[goals]",
        &["position"],
    );
    // Angles and positions at once.
    refused(
        "angles_deg = [-40.0, 0.0, 40.0]",
        "angles_deg = [-40.0, 0.0, 40.0]\npositions = [[2.0, 0.0], [0.0, 2.0]]",
        &["`goals`", "one way"],
    );
    // Positions too close to each other and to the start.
    refused(
        "angles_deg = [-40.0, 0.0, 40.0]",
        "positions = [[2.0, 0.0], [2.1, 0.0]]",
        &["`goals.positions[1]`", "apart"],
    );
    refused(
        "angles_deg = [-40.0, 0.0, 40.0]",
        "positions = [[0.1, 0.0], [2.1, 0.0]]",
        &["`goals.positions[0]`", "from the start"],
    );
    // A layout file named in text that is not a file.
    refused(
        "angles_deg = [-40.0, 0.0, 40.0]",
        "file = \"room.toml\"",
        &["goals.file", "read from a file"],
    );
}

#[test]
fn a_bad_layout_file_is_named_with_its_line() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(
        d.path().join("lab.toml"),
        "positions = [[2.0, 0.0],\n  [2.0, \"x\"]]\n",
    )
    .unwrap();
    let study = d.path().join("s.toml");
    std::fs::write(
        &study,
        replace("angles_deg = [-40.0, 0.0, 40.0]", "file = \"lab.toml\""),
    )
    .unwrap();
    let e = Study::from_file(&study).unwrap_err().to_string();
    assert!(
        e.contains("lab.toml:2:") && e.contains("not a layout file"),
        "{e}"
    );
    std::fs::remove_file(d.path().join("lab.toml")).unwrap();
    let e = Study::from_file(&study).unwrap_err();
    assert!(format!("{e:#}").contains("lab.toml"), "{e:#}");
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
    refused(
        "peak_speed = { uniform = [0.6, 1.0] }",
        "peak_speed = { normal = [0.8, 0.5] }",
        &["traits.peak_speed", "min/max"],
    );
    refused(
        "peak_speed = { uniform = [0.6, 1.0] }",
        "peak_speed = { uniform = [1.0, 0.6] }",
        &["traits.peak_speed", "lo <= hi"],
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

    let t = replace("interactions = 619", "interactions = 6.5");
    let e = err(&t);
    assert!(
        e.contains("interactions") && e.contains(&format!(":{}:", line_of(&t, "interactions ="))),
        "{e}"
    );

    refused("seed = 2023", "seed = -1", &["seed"]);
}

#[test]
fn missing_key_and_syntax_error() {
    refused("interactions = 619\n", "", &["interactions", "missing"]);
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

/// Writes `files` (name, text) into a fresh folder.
fn folder(files: &[(&str, &str)]) -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    for (name, text) in files {
        std::fs::write(d.path().join(name), text).unwrap();
    }
    d
}

/// The error of loading `name` in folder `d`, as text.
fn file_err(d: &tempfile::TempDir, name: &str) -> String {
    Study::from_file(d.path().join(name))
        .unwrap_err()
        .to_string()
}

/// The path of `name` in folder `d`, as the errors print it.
fn path_in(d: &tempfile::TempDir, name: &str) -> String {
    d.path().join(name).display().to_string()
}

#[test]
fn a_missing_base_is_named_with_the_including_line() {
    let top = "# a study\nbase = \"nothere.toml\"\nname = \"x\"\n";
    let d = folder(&[("top.toml", top)]);
    let path = d.path().join("top.toml");
    let e = Study::from_file(&path).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}:2:8: `base`: ", path.display())),
        "{e}"
    );
    assert!(
        e.contains("nothere.toml") && e.contains(&path_in(&d, "nothere.toml")),
        "names the file looked for: {e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
    // A built-in name that is not beside the file: the hint says how to
    // name the built-in study.
    let d = folder(&[("top.toml", "base = \"icmi23.toml\"\n")]);
    let e = file_err(&d, "top.toml");
    assert!(e.contains("`builtin:icmi23.toml`"), "{e}");
    let d = folder(&[("top.toml", "base = \"builtin:icmi99\"\n")]);
    let e = file_err(&d, "top.toml");
    assert!(
        e.contains("no built-in study `icmi99`") && e.contains("builtin:quick.toml"),
        "{e}"
    );
    let d = folder(&[("top.toml", "base = 3\n")]);
    let e = file_err(&d, "top.toml");
    assert!(
        e.contains(":1:8: `base`: expected the base study as a non-empty string"),
        "{e}"
    );
}

#[test]
fn a_cycle_of_bases_is_refused_naming_the_files() {
    let d = folder(&[
        ("a.toml", "base = \"b.toml\"\nname = \"a\"\n"),
        ("b.toml", "name = \"b\"\nbase = \"c.toml\"\n"),
        ("c.toml", "\n\nbase = \"./a.toml\"\n"),
    ]);
    let p = |n: &str| path_in(&d, n);
    let e = file_err(&d, "a.toml");
    // Reported where the cycle closes (c.toml's `base`), with the chain.
    assert!(
        e.starts_with(&format!("{}:3:8: `base`: ", p("c.toml"))),
        "{e}"
    );
    assert!(
        e.contains(&format!(
            "{} -> {} -> {} -> {}",
            p("a.toml"),
            p("b.toml"),
            p("c.toml"),
            d.path().join("./a.toml").display()
        )),
        "{e}"
    );
    assert!(e.contains("cycle"), "{e}");
    // A file naming itself.
    let d = folder(&[("self.toml", "base = \"self.toml\"\n")]);
    let e = file_err(&d, "self.toml");
    assert!(e.contains("cycle"), "{e}");
}

#[test]
fn an_error_inside_a_base_names_the_base_file_line_and_key() {
    let top = "base = \"base.toml\"\nname = \"top\"\n";
    // An unknown key in the base.
    let base = replace(
        "arrival_radius = 0.15",
        "arrival_radius = 0.15\narival_radius = 0.2",
    );
    let d = folder(&[("top.toml", top), ("base.toml", &base)]);
    let e = file_err(&d, "top.toml");
    let bp = path_in(&d, "base.toml");
    assert!(
        e.starts_with(&format!(
            "{bp}:{}:1: `timing.arival_radius`: ",
            line_of(&base, "arival_radius")
        )),
        "{e}"
    );
    // A value out of range in the base (found by the checks after the merge).
    let base = replace("max_duration = 20.0", "max_duration = -3.0");
    let d = folder(&[("top.toml", top), ("base.toml", &base)]);
    let e = file_err(&d, "top.toml");
    let bp = path_in(&d, "base.toml");
    assert!(
        e.starts_with(&format!("{bp}:{}:", line_of(&base, "max_duration"))),
        "{e}"
    );
    assert!(
        e.contains("`timing.max_duration`") && e.contains("-3"),
        "{e}"
    );
    // A syntax error in the base.
    let base = replace("seed = 2023", "seed = = 2023");
    let d = folder(&[("top.toml", top), ("base.toml", &base)]);
    let e = file_err(&d, "top.toml");
    let bp = path_in(&d, "base.toml");
    assert!(
        e.starts_with(&format!("{bp}:{}:", line_of(&base, "seed = ="))),
        "{e}"
    );
    // The same bad value overridden by the including file is no error; set
    // in the including file it is the including file's.
    let base = replace("max_duration = 20.0", "max_duration = -3.0");
    let fixed = format!("{top}[timing]\nmax_duration = 25.0\n");
    let d = folder(&[("top.toml", &fixed), ("base.toml", &base)]);
    let s = Study::from_file(d.path().join("top.toml")).unwrap();
    assert_eq!(s.timing.max_duration, 25.0);
    let bad = format!("{top}[timing]\nmax_duration = -4.0\n");
    let d = folder(&[("top.toml", &bad), ("base.toml", ICMI23_TOML)]);
    let e = file_err(&d, "top.toml");
    let tp = path_in(&d, "top.toml");
    assert!(
        e.starts_with(&format!("{tp}:4:1: `timing.max_duration`: -4")),
        "{e}"
    );
}

#[test]
fn unknown_keys_in_an_including_file_stay_errors() {
    let top = "base = \"builtin:icmi23\"\nname = \"x\"\n[noise]\nmocap_noise = 1.0\n";
    let e = err(top);
    assert!(e.starts_with("bad.toml:4:1: `noise.mocap_noise`: "), "{e}");
    let e = err("base = \"icmi23.toml\"\n[weather]\nrain = 1.0\n");
    assert!(e.starts_with("bad.toml:2:") && e.contains("weather"), "{e}");
}
