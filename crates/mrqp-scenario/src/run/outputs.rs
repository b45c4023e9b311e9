//! A scenario end to end: the method asked for, the other reconstruction method and the hand-target
//! comparison, then `log.csv`, the plots and `summary.json` in the output folder.

use std::path::Path;

use crate::report::{
    self, Comparison, Figure, GroundPath, GroundPolygon, LinePlot, MaxRms, MinMean, PullForce, StepTime,
    Summary, TopPanel, TopView, Tracking,
};

use super::{Method, RunOptions, RunResult, ScenarioError, run};

/// What a scenario run produced.
#[derive(Debug)]
pub struct Outcome {
    /// The summary written to `summary.json`.
    pub summary: Summary,
    /// The runs: the method asked for, the other reconstruction method, the hand-target comparison.
    pub runs: Vec<RunResult>,
}

fn series(plot: LinePlot, r: &RunResult, label: &str, f: impl Fn(&super::Tick) -> f64) -> LinePlot {
    plot.with_series(
        label,
        r.ticks.iter().map(|t| t.t).collect(),
        r.ticks.iter().map(f).collect(),
    )
}

fn tracking(r: &RunResult) -> Tracking {
    let hands: Vec<f64> = r.ticks.iter().filter(|t| t.grasp).map(|t| t.hand_error).collect();
    let com: Vec<f64> = r.ticks.iter().filter(|t| t.grasp).map(|t| t.com_error).collect();
    Tracking::from_errors(&hands, &com)
}

fn outside(r: &RunResult) -> Vec<(f64, f64, String)> {
    let mut out = Vec::new();
    let mut start = None;
    for t in &r.ticks {
        match (t.human_margin < 0.0, start) {
            (true, None) => start = Some(t.t),
            (false, Some(s)) => {
                out.push((s, t.t, "human CoM outside its support".to_string()));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(last)) = (start, r.ticks.last()) {
        out.push((s, last.t, "human CoM outside its support".to_string()));
    }
    out
}

fn pull(r: &RunResult) -> PullForce {
    let f: Vec<f64> = r.ticks.iter().map(|t| t.pull_force).collect();
    let o: Vec<bool> = r.ticks.iter().map(|t| t.human_margin < 0.0).collect();
    PullForce::from_series(&f, &o)
}

fn backward_shift(r: &RunResult) -> f64 {
    let Some(first) = r.ticks.first() else {
        return f64::NAN;
    };
    let d = r.human_to_robot;
    r.ticks
        .iter()
        .map(|t| (t.robot_com[0] - first.robot_com[0]) * d[0] + (t.robot_com[1] - first.robot_com[1]) * d[1])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Runs the scenario of `opts` (its method, the other reconstruction method, the hand-target comparison)
/// and writes `log.csv` (the method asked for), `log_<method>.csv` (the others), the plots and
/// `summary.json` into `out_dir`. A run that stops early still writes everything it has; the error is
/// returned after the outputs are written.
pub fn run_scenario(opts: &RunOptions, out_dir: &Path) -> Result<Outcome, ScenarioError> {
    std::fs::create_dir_all(out_dir).map_err(|e| {
        ScenarioError::Setup(format!(
            "cannot create {} ({e}); choose another --out",
            out_dir.display()
        ))
    })?;
    let other = if opts.method == Method::Cascaded {
        Method::Single
    } else {
        Method::Cascaded
    };
    let mut runs = Vec::new();
    for (i, method) in [opts.method, other, Method::HandTarget].into_iter().enumerate() {
        let o = RunOptions {
            method,
            ..opts.clone()
        };
        let name = if i == 0 {
            "log.csv".to_string()
        } else {
            format!("log_{}.csv", method.name())
        };
        runs.push(run(&o, Some(&out_dir.join(name)))?);
    }
    let (main, second, hand) = (&runs[0], &runs[1], &runs[2]);
    let (single, cascaded) = if opts.method == Method::Cascaded {
        (second, main)
    } else {
        (main, second)
    };

    let mut plots = Vec::new();
    let fig4 = Figure {
        title: format!(
            "{}: reconstructed human vs motion capture (paper Fig. 4)",
            opts.scenario
        ),
        panels: vec![
            series(
                series(
                    LinePlot::new("hand position error", "time (s)", "error (m)"),
                    single,
                    "single MRQP",
                    |t| t.hand_error,
                ),
                cascaded,
                "cascaded QP-MRQP",
                |t| t.hand_error,
            ),
            series(
                series(
                    LinePlot::new("CoM position error", "time (s)", "error (m)"),
                    single,
                    "single MRQP",
                    |t| t.com_error,
                ),
                cascaded,
                "cascaded QP-MRQP",
                |t| t.com_error,
            ),
        ],
    };
    plots.extend(report::write_figure(out_dir, "fig4_tracking", &fig4)?);
    let mut force = series(
        series(
            LinePlot::new(
                "interaction force along x on the robot's right hand (paper Fig. 6)",
                "time (s)",
                "force felt by the robot (N)",
            ),
            main,
            "whole-body human model",
            |t| t.right_hand_fx,
        ),
        hand,
        "human as a hand target only",
        |t| t.right_hand_fx,
    );
    for s in outside(main) {
        force = force.with_shade(s.0, s.1, s.2);
    }
    let fig6 = Figure {
        title: format!("{}: interaction force", opts.scenario),
        panels: vec![force],
    };
    plots.extend(report::write_figure(out_dir, "fig6_force", &fig6)?);
    let top = TopView {
        title: format!("{}: CoM ground projection vs support polygon", opts.scenario),
        panels: vec![
            TopPanel {
                title: "robot".into(),
                polygons: vec![GroundPolygon {
                    label: "robot support".into(),
                    points: main.robot_polygon.clone(),
                }],
                paths: vec![GroundPath {
                    label: "robot CoM".into(),
                    points: main
                        .ticks
                        .iter()
                        .map(|t| [t.robot_com[0], t.robot_com[1]])
                        .collect(),
                }],
            },
            TopPanel {
                title: "human".into(),
                polygons: vec![GroundPolygon {
                    label: "human support".into(),
                    points: main.human_polygon.clone(),
                }],
                paths: vec![GroundPath {
                    label: "human CoM".into(),
                    points: main
                        .ticks
                        .iter()
                        .map(|t| [t.human_com[0], t.human_com[1]])
                        .collect(),
                }],
            },
        ],
    };
    plots.extend(report::write_top_view(out_dir, "com_support", &top)?);

    let mut s = Summary::new(
        opts.scenario.clone(),
        if opts.method == Method::Cascaded {
            report::Method::Cascaded
        } else {
            report::Method::Single
        },
    );
    s.control_rate_hz = opts.rate_hz;
    s.ticks = main.ticks.len() as u64;
    s.duration_s = main.ticks.last().map_or(0.0, |t| t.t);
    s.qp_failures = main.qp_failures as u64;
    let times: Vec<f64> = main.ticks.iter().map(|t| t.step_us).collect();
    s.step_time_us = StepTime::from_us(&times);
    s.human_tracking_error_m = tracking(main);
    s.cascaded = Some(tracking(cascaded));
    let rm: Vec<f64> = main.ticks.iter().map(|t| t.robot_margin).collect();
    let hm: Vec<f64> = main.ticks.iter().map(|t| t.human_margin).collect();
    s.robot_com_margin_m = MinMean::of(&rm);
    s.human_com_margin_m = MinMean::of(&hm);
    s.robot_pull_force_n = pull(main);
    s.robot_com_backward_shift_m = backward_shift(main);
    let ys: Vec<f64> = main.ticks.iter().map(|t| t.pole[1]).collect();
    s.pole_lateral_travel_m = ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - ys.iter().cloned().fold(f64::INFINITY, f64::min);
    let mirror: Vec<f64> = main
        .ticks
        .iter()
        .filter(|t| t.grasp)
        .map(|t| t.mirror_error)
        .collect();
    s.robot_mirror_error_m = MaxRms::of(&mirror);
    s.robot_human_min_distance_m = main
        .ticks
        .iter()
        .map(|t| t.robot_human_distance)
        .fold(f64::INFINITY, f64::min);
    s.plots = plots;
    let hp = pull(hand);
    let mut metrics = std::collections::BTreeMap::new();
    metrics.insert("hand_target_robot_pull_force_max_n".to_string(), hp.max);
    metrics.insert(
        "hand_target_robot_pull_force_mean_while_human_outside_n".to_string(),
        hp.mean_while_human_outside,
    );
    metrics.insert(
        "whole_body_robot_pull_force_max_n".to_string(),
        s.robot_pull_force_n.max,
    );
    metrics.insert(
        "whole_body_robot_pull_force_mean_while_human_outside_n".to_string(),
        s.robot_pull_force_n.mean_while_human_outside,
    );
    metrics.insert(
        "hand_target_robot_com_backward_shift_m".to_string(),
        backward_shift(hand),
    );
    metrics.insert(
        "whole_body_robot_com_backward_shift_m".to_string(),
        s.robot_com_backward_shift_m,
    );
    s.comparison = Some(Comparison {
        description: "the same run with the robot unaware of the human's whole-body dynamics: the human is \
                      only a moving hand target holding the pole (robot and pole in the QP)"
            .to_string(),
        metrics,
    });
    for r in &runs {
        if let Some(e) = &r.stopped {
            s.notes
                .push(format!("{} run stopped early: {e}", r.method.name()));
        }
    }
    report::write_summary(out_dir.join("summary.json"), &s)?;
    Ok(Outcome { summary: s, runs })
}
