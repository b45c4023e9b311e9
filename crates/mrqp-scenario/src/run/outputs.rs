//! A scenario end to end: the method asked for, the other reconstruction method and the hand-target
//! comparison, then `log.csv`, the plots and `summary.json` in the output folder.

use std::path::{Path, PathBuf};

use std::collections::BTreeMap;
use std::time::Instant;

use crate::report::{
    self, Comparison, Figure, GroundPath, GroundPolygon, LinePlot, MaxRms, MinMean, PhysicsRun,
    PhysicsSummary, PullForce, StepTime, Summary, TopPanel, TopView, Tracking,
};

use super::system::GRASP_CONTACTS;
use super::{Method, RobotPolicy, RunOptions, RunResult, ScenarioError, run};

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

/// A centre of pressure closer than this to its sole's edge (m) counts as at the edge.
pub const COP_EDGE_M: f64 = 0.001;

/// The physics figures of one run (`wall_s`: its wall time, for the real-time factor; NaN when not
/// known).
pub fn physics_run(r: &RunResult, description: &str, wall_s: f64) -> PhysicsRun {
    let p: Vec<&super::PhysicsTick> = r.ticks.iter().filter_map(|t| t.physics.as_ref()).collect();
    let max = |f: &dyn Fn(&super::PhysicsTick) -> f64| p.iter().map(|x| f(x)).fold(f64::NAN, f64::max);
    let fell_at = r
        .ticks
        .iter()
        .find(|t| t.physics.as_ref().is_some_and(|x| x.robot_fell()))
        .map_or(f64::NAN, |t| t.t);
    let human_fell = p.iter().any(|x| x.human_fell());
    let margins: Vec<f64> = p
        .iter()
        .map(|x| x.robot_cop_margin_m)
        .filter(|x| x.is_finite())
        .collect();
    let grasp: Vec<&super::Tick> = r
        .ticks
        .iter()
        .filter(|t| t.grasp && t.physics.is_some())
        .collect();
    let mut err = Vec::new();
    let (mut step_qp, mut step_meas) = (f64::NAN, f64::NAN);
    let mut pull_meas = f64::NAN;
    let d = r.human_to_robot;
    for (k, t) in grasp.iter().enumerate() {
        let Some(x) = &t.physics else { continue };
        for g in 0..2 {
            let e: f64 = (0..3)
                .map(|i| (x.robot_grip_force[g][i] - x.qp_grip_force[g][i]).powi(2))
                .sum::<f64>()
                .sqrt();
            err.push(e);
        }
        let fx: f64 = (0..2).map(|g| x.robot_grip_force[g][0]).sum();
        let fy: f64 = (0..2).map(|g| x.robot_grip_force[g][1]).sum();
        pull_meas = pull_meas.max(fx * d[0] + fy * d[1]);
        if k > 0
            && let Some(prev) = &grasp[k - 1].physics
        {
            for g in 0..2 {
                let dist = |a: &[f64; 3], b: &[f64; 3]| {
                    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
                };
                step_qp = step_qp.max(dist(&x.qp_grip_force[g], &prev.qp_grip_force[g]));
                step_meas = step_meas.max(dist(&x.robot_grip_force[g], &prev.robot_grip_force[g]));
            }
        }
    }
    let hands: Vec<f64> = r.ticks.iter().filter(|t| t.grasp).map(|t| t.hand_error).collect();
    let sim_s = r.ticks.last().map_or(0.0, |t| t.t);
    PhysicsRun {
        description: description.to_string(),
        robot_fell: fell_at.is_finite(),
        robot_fell_at_s: fell_at,
        robot_max_tilt_deg: max(&|x| x.robot_tilt_deg),
        robot_max_base_drop_m: max(&|x| x.robot_drop_m),
        foot_slip_m: max(&|x| x.foot_slip_m),
        robot_cop_margin_m: MinMean::of(&margins),
        robot_cop_at_edge_ticks: margins.iter().filter(|m| **m < COP_EDGE_M).count() as u64,
        robot_other_floor_contact_ticks: p.iter().filter(|x| x.robot_other_floor_contacts > 0).count() as u64,
        human_fell,
        human_max_tilt_deg: max(&|x| x.human_tilt_deg),
        pole_drop_m: max(&|x| x.pole_drop_m),
        human_hand_error_m: MaxRms::of(&hands),
        grasp_force_error_n: MaxRms::of(&err),
        grasp_force_max_step_qp_n: step_qp,
        grasp_force_max_step_measured_n: step_meas,
        robot_pull_force_measured_max_n: pull_meas,
        physics_step_us: StepTime::from_us(&p.iter().map(|x| x.physics_step_us).collect::<Vec<_>>()),
        real_time_factor: if wall_s > 0.0 { sim_s / wall_s } else { f64::NAN },
        stopped: r.stopped.as_ref().map(|e| e.to_string()),
    }
}

/// Runs the scenario of `opts` (its method, the other reconstruction method, the hand-target comparison;
/// under physics also the negative control of a robot holding its first posture) and writes `log.csv` (the
/// method asked for), `log_<method>.csv` (the others), the plots and `summary.json` into `out_dir`. A run
/// that stops early still writes everything it has; the error is returned after the outputs are written.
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
    let (mut runs, mut walls, mut logs) = (Vec::new(), Vec::new(), Vec::new());
    for (i, method) in [opts.method, other, Method::HandTarget].into_iter().enumerate() {
        // Only the run asked for is dumped.
        let o = RunOptions {
            method,
            dump_qp: if i == 0 { opts.dump_qp.clone() } else { None },
            ..opts.clone()
        };
        let name = if i == 0 {
            "log.csv".to_string()
        } else {
            format!("log_{}.csv", method.name())
        };
        let log = out_dir.join(name);
        let start = Instant::now();
        runs.push(run(&o, Some(&log))?);
        walls.push(start.elapsed().as_secs_f64());
        logs.push(log);
    }
    // Under physics, the negative control: the same human motion with the robot holding its first posture.
    if let Some(p) = &opts.physics
        && p.policy == RobotPolicy::Controlled
    {
        let mut hold = p.clone();
        hold.policy = RobotPolicy::HoldPosture;
        let o = RunOptions {
            physics: Some(hold),
            progress: false,
            dump_qp: None,
            ..opts.clone()
        };
        let log = out_dir.join("log_hold_posture.csv");
        let start = Instant::now();
        runs.push(run(&o, Some(&log))?);
        walls.push(start.elapsed().as_secs_f64());
        logs.push(log);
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
                    LinePlot::new("worst hand position error", "time (s)", "error (m)"),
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
    if opts.physics.is_some() {
        // The force the robot's right hand feels, as measured in the physics (minus the weld's force on the
        // pole); before the grasp there is none.
        force = series(force, main, "whole-body human model, measured in physics", |t| {
            t.physics.as_ref().map_or(
                f64::NAN,
                |p| {
                    if t.grasp { -p.robot_grip_force[0][0] } else { 0.0 }
                },
            )
        });
    }
    for s in outside(main) {
        force = force.with_shade(s.0, s.1, s.2);
    }
    let fig6 = Figure {
        title: format!("{}: interaction force", opts.scenario),
        panels: vec![force],
    };
    plots.extend(report::write_figure(out_dir, "fig6_force", &fig6)?);
    plots.extend(com_support(&opts.scenario, main, out_dir)?);

    let mut s = Summary::new(
        opts.scenario.clone(),
        if opts.method == Method::Cascaded {
            report::Method::Cascaded
        } else {
            report::Method::Single
        },
    );
    s.control_rate_hz = opts.rate_hz;
    main_figures(&mut s, main, Some(&out_dir.join("log.csv")))?;
    s.cascaded = Some(tracking(cascaded));
    s.plots = plots;
    let hp = pull(hand);
    let mut metrics = std::collections::BTreeMap::new();
    metrics.insert(
        "hand_target_robot_pull_force_both_hands_max_n".to_string(),
        hp.max,
    );
    metrics.insert(
        "hand_target_robot_pull_force_both_hands_mean_while_human_outside_n".to_string(),
        hp.mean_while_human_outside,
    );
    metrics.insert(
        "whole_body_robot_pull_force_both_hands_max_n".to_string(),
        s.robot_pull_force_n.max,
    );
    metrics.insert(
        "whole_body_robot_pull_force_both_hands_mean_while_human_outside_n".to_string(),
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
    if let Some(p) = &opts.physics {
        let what = |r: &RunResult| {
            let policy = match r.physics.as_ref().map(|x| x.policy) {
                Some(RobotPolicy::HoldPosture) => {
                    "robot holding its first posture (PD with gravity compensation)"
                }
                _ => "robot driven by the controller",
            };
            format!(
                "{} method, {policy}, {} control",
                r.method.name(),
                p.control.name()
            )
        };
        let mut controls = BTreeMap::new();
        controls.insert(
            "other_method".to_string(),
            physics_run(&runs[1], &what(&runs[1]), walls[1]),
        );
        controls.insert(
            "hand_target".to_string(),
            physics_run(&runs[2], &what(&runs[2]), walls[2]),
        );
        if let Some(r) = runs.get(3) {
            controls.insert("hold_posture".to_string(), physics_run(r, &what(r), walls[3]));
        }
        s.physics = Some(PhysicsSummary {
            engine: p.name.clone(),
            physics_step_s: p.timestep_s,
            control: p.control.name().to_string(),
            human: p.human.name().to_string(),
            main: physics_run(main, &what(main), walls[0]),
            controls,
        });
    }
    s.notes.extend(opts.robot.summary_note());
    for r in &runs {
        if let Some(e) = &r.stopped {
            let who = match r.physics.as_ref().map(|x| x.policy) {
                Some(RobotPolicy::HoldPosture) => "hold-posture control".to_string(),
                _ => format!("{} run", r.method.name()),
            };
            s.notes.push(format!("{who} stopped early: {e}"));
        }
    }
    // The 3D replay of the runs (replay.html, crates/mrqp-replay); if it cannot be written, the summary says why.
    let page = out_dir.join("replay.html");
    if let Err(e) = write_replay_page(opts, &page, &runs, &logs, serde_json::to_value(&s).ok()) {
        s.notes.push(format!("replay.html not written: {e}"));
    }
    report::write_summary(out_dir.join("summary.json"), &s)?;
    Ok(Outcome { summary: s, runs })
}

/// The CoM-versus-support top view of a run (`com_support.png`, `.svg`): the files written.
pub(super) fn com_support(
    scenario: &str,
    main: &RunResult,
    out_dir: &Path,
) -> Result<Vec<String>, ScenarioError> {
    let top = TopView {
        title: format!("{}: CoM ground projection vs support polygon", scenario),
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
    Ok(report::write_top_view(out_dir, "com_support", &top)?)
}

/// The summary's figures of the main run: ticks, step times, tracking, margins, forces, mirror error,
/// distances, and the grasp force steps from its log (`out_dir/log.csv`; `None`: a run without a log, the
/// steps left unmeasured).
pub(super) fn main_figures(
    s: &mut Summary,
    main: &RunResult,
    log: Option<&Path>,
) -> Result<(), ScenarioError> {
    s.ticks = main.ticks.len() as u64;
    s.duration_s = main.ticks.last().map_or(0.0, |t| t.t);
    s.qp_failures = main.qp_failures as u64;
    let times: Vec<f64> = main.ticks.iter().map(|t| t.step_us).collect();
    s.step_time_us = StepTime::from_us(&times);
    s.human_tracking_error_m = tracking(main);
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
    if let Some(log) = log {
        s.grasp_force_max_step_n = report::grasp_force_max_steps(log, &GRASP_CONTACTS)?;
    }
    Ok(())
}

/// The controller's collision geometries ([`super::system::collision_parts`]) as the replay draws them.
fn collision_shapes(
    profile: &super::robot::RobotProfile,
    robot: &str,
) -> Result<Vec<mrqp_replay::CollisionShape>, String> {
    use mrqp_collision::Shape;
    use mrqp_replay::{CollisionKind, CollisionShape};
    let parts = super::system::collision_parts(profile).map_err(|e| e.to_string())?;
    Ok(parts
        .into_iter()
        .filter_map(|p| {
            let kind = match p.geometry.shape() {
                Shape::Sphere { radius } => CollisionKind::Sphere { radius: *radius },
                Shape::Capsule { a, b, radius } => CollisionKind::Capsule {
                    a: a.to_array(),
                    b: b.to_array(),
                    radius: *radius,
                },
                Shape::Cuboid { half_extents } => CollisionKind::Box {
                    half_extents: half_extents.to_array(),
                },
                // The scenarios have no hull; the page draws the three kinds above.
                _ => return None,
            };
            Some(CollisionShape {
                entity: if p.on_robot { robot } else { super::HUMAN }.to_string(),
                frame: p.frame.to_string(),
                name: p.name.to_string(),
                kind,
                frame_from_shape: *p.geometry.link_from_geometry(),
            })
        })
        .collect())
}

/// Writes the 3D replay `page` (a self-contained HTML file, `crates/mrqp-replay`) of `runs`, run with `opts`,
/// whose logs are `logs` (one per run, same order; the first run is the main one, the others can be toggled
/// into its scene), with `summary` (JSON) in the side panel when given. The models are built again from
/// `opts` (the take is read again for the human). Used by [`run_scenario`], live runs and sweeps.
pub fn write_replay_page(
    opts: &RunOptions,
    page: &Path,
    runs: &[RunResult],
    logs: &[PathBuf],
    summary: Option<serde_json::Value>,
) -> Result<(), String> {
    use super::{HUMAN, HUMAN_PALMS, POLE};
    if logs.len() != runs.len() {
        return Err(format!("{} runs but {} logs", runs.len(), logs.len()));
    }
    use mrqp_replay::{ArrowAt, ContactArrow, Entity, Ghost, Look, ReplayInput, RunInput};
    let (_, human) = super::read_take(opts).map_err(|e| e.to_string())?;
    let m = super::load_models(&opts.robot_urdf, &opts.robot, human).map_err(|e| e.to_string())?;
    let (robot, palms) = (m.profile.name.as_str(), m.profile.palm_frames());
    let arrow = |contact: &str, entity: &str, at: ArrowAt| ContactArrow {
        contact: contact.to_string(),
        entity: entity.to_string(),
        at,
    };
    let at = |frame: &str| ArrowAt::Frame(frame.to_string());
    let label = |r: &RunResult| match (r.method, r.physics.as_ref().map(|p| p.policy)) {
        (_, Some(RobotPolicy::HoldPosture)) => "robot holding its first posture (control)",
        (Method::Single, _) => "single MRQP",
        (Method::Cascaded, _) => "cascaded QP-MRQP",
        (Method::HandTarget, _) => "human as a hand target only",
    };
    let title = format!("{}: {}", opts.scenario, runs.first().map_or("", label));
    let subtitle = format!(
        "{}, {} Hz control",
        opts.physics
            .as_ref()
            .map_or("kinematic integration".to_string(), |p| format!(
                "{}, {} control",
                p.name,
                p.control.name()
            )),
        opts.rate_hz
    );
    let runs = runs
        .iter()
        .zip(logs)
        .map(|(r, log)| RunInput {
            label: label(r).to_string(),
            log: log.clone(),
            supports: vec![
                (robot.to_string(), r.robot_polygon.clone()),
                (HUMAN.to_string(), r.human_polygon.clone()),
            ],
            stopped: r.stopped.as_ref().map(|e| e.to_string()),
        })
        .collect();
    let input = ReplayInput {
        title,
        subtitle,
        entities: vec![
            Entity {
                name: robot,
                model: &m.robot,
                look: Look::Urdf(&opts.robot_urdf),
            },
            Entity {
                name: HUMAN,
                model: &m.human,
                look: Look::Human(&m.human_model),
            },
            Entity {
                name: POLE,
                model: &m.pole,
                look: Look::Cylinder,
            },
        ],
        ghosts: vec![Ghost {
            prefix: "human_ref",
            of: HUMAN,
            label: "motion capture reference",
        }],
        contacts: vec![
            arrow("robot_left_foot", robot, ArrowAt::Floor),
            arrow("robot_right_foot", robot, ArrowAt::Floor),
            arrow("human_right_foot", HUMAN, ArrowAt::Floor),
            arrow("human_left_foot", HUMAN, ArrowAt::Floor),
            arrow("robot_right_grip", robot, at(palms[0])),
            arrow("robot_left_grip", robot, at(palms[1])),
            arrow("human_right_grip", HUMAN, at(HUMAN_PALMS[0])),
            arrow("human_left_grip", HUMAN, at(HUMAN_PALMS[1])),
            arrow("human_hand_target", POLE, at(POLE)),
        ],
        collision: collision_shapes(&m.profile, robot)?,
        runs,
        summary,
        web_dir: None,
        display_rate_hz: mrqp_replay::DISPLAY_RATE_HZ,
    };
    mrqp_replay::write(page, &input)
        .map(|_| ())
        .map_err(|e| e.to_string())
}
