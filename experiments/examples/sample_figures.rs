//! Renders the figure writers on synthetic plain data into a folder, to look
//! at the layout without running a study: `cargo run -p experiments
//! --example sample_figures -- OUT_DIR`.

use experiments::plot::{write_confusions, write_figure, Confusion};
use experiments::traces::{figure2, figure5, PartnerTrace};

fn trace(c: f64, goal: u8) -> PartnerTrace {
    let time: Vec<f64> = (0..1400).map(|i| f64::from(i) * 0.005).collect();
    let hump = |c: f64, a: f64| {
        time.iter()
            .map(|&t| a * (-(t - c).powi(2) * 8.0).exp())
            .collect::<Vec<_>>()
    };
    PartnerTrace {
        title: format!("partner 1 (H{goal})"),
        raw_power: hump(c, 3.0),
        proj_power: vec![hump(c, 2.5), hump(c + 0.2, 1.0), hump(c + 0.4, -0.5)],
        predicted: time
            .iter()
            .map(|&t| (t > 1.2).then_some(if t > c - 0.2 { goal } else { 0 }))
            .collect(),
        truth: Some(
            time.iter()
                .map(|&t| if t > c - 0.4 { goal } else { 0 })
                .collect(),
        ),
        idle: Some((1.0, c - 0.4)),
        action: Some((c - 0.4, c)),
        beep: 1.0,
        time,
    }
}

fn main() {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "sample_figures".into());
    let dir = std::path::Path::new(&out);
    std::fs::create_dir_all(dir).expect("create output folder");
    write_figure(
        dir,
        "fig2",
        &figure2("synthetic", &[trace(2.0, 1), trace(2.2, 1)]),
    )
    .expect("fig2");
    let cases = vec![
        (
            "(a) non-conflicting".to_owned(),
            [trace(2.0, 1), trace(2.1, 1)],
        ),
        ("(b) conflicting".to_owned(), [trace(2.0, 3), trace(2.4, 1)]),
    ];
    write_figure(dir, "fig5", &figure5(&cases, 3)).expect("fig5");
    let c = Confusion {
        title: "adaboost".into(),
        labels: vec!["idle".into(), "g1".into(), "g2".into(), "g3".into()],
        counts: vec![
            vec![98.0, 1.0, 1.0, 0.0],
            vec![2.0, 80.0, 18.0, 0.0],
            vec![3.0, 15.0, 70.0, 12.0],
            vec![0.0, 1.0, 19.0, 80.0],
        ],
    };
    write_confusions(
        dir,
        "fig4",
        "Figure 4",
        4,
        &[c.clone(), c.clone(), c.clone(), c],
    )
    .expect("fig4");
}
