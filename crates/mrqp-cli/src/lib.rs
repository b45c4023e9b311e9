//! The `mrqp` command's building blocks: the MuJoCo physics of the scenarios, the printed report and the
//! lean sweep. The command itself is `src/main.rs`; `cargo xtask scenario` and `cargo xtask sweep` fetch the
//! models and MuJoCo, then run it.

use std::path::Path;
use std::sync::Arc;

use anyhow::{Context, Result};
use mrqp_mujoco::MujocoSim;
use mrqp_scenario::report::Summary;
use mrqp_scenario::run::{
    ControlMode, HumanDrive, Method, Physics, RobotActuation, RobotPolicy, RunOptions, RunResult,
    physics_run, run, write_replay_page,
};
use mrqp_sim::Simulator;
use serde::Serialize;

/// The scenarios' physics through MuJoCo: JVRC-1's armature and mc_mujoco's gains ([`mrqp_mujoco::jvrc1`]),
/// the given control mode and human drive, physics step `timestep_s` (s).
pub fn mujoco_physics(control: ControlMode, human: HumanDrive, timestep_s: f64) -> Physics {
    Physics {
        name: "mujoco 3.17.0".to_string(),
        engine: Arc::new(|w| Ok(Box::new(MujocoSim::new(w)?) as Box<dyn Simulator>)),
        robot: RobotActuation {
            gains: Arc::new(mrqp_mujoco::jvrc1::position_gains),
            armature: Arc::new(mrqp_mujoco::jvrc1::armature),
            damping: mrqp_mujoco::jvrc1::DAMPING,
        },
        control,
        human,
        policy: RobotPolicy::Controlled,
        timestep_s,
    }
}

/// Prints the summary's headline figures.
pub fn print_summary(s: &Summary, name: &str, method: Method, rate: f64, out: &Path) {
    println!(
        "scenario {name} ({}, {rate} Hz): {} ticks, {} QP failures",
        method.name(),
        s.ticks,
        s.qp_failures
    );
    println!(
        "  step time median {:.0} us, p99 {:.0} us, max {:.0} us",
        s.step_time_us.median, s.step_time_us.p99, s.step_time_us.max
    );
    println!(
        "  human CoM margin min {:.3} m; robot CoM margin min {:.3} m; robot pull max {:.1} N (both hands); robot CoM back {:.3} m",
        s.human_com_margin_m.min,
        s.robot_com_margin_m.min,
        s.robot_pull_force_n.max,
        s.robot_com_backward_shift_m
    );
    println!("{}", tracking_line(s));
    if let Some(l) = &s.live {
        println!(
            "  live {}: latency median {:.0} us, p99 {:.0} us, max {:.0} us; {} poses, {} lost, {} late, {} duplicates, {} rejected; {} ticks held, {} deadline misses",
            l.address,
            l.latency_us.median,
            l.latency_us.p99,
            l.latency_us.max,
            l.poses,
            l.lost,
            l.late,
            l.duplicates,
            l.rejected.values().sum::<u64>(),
            l.ticks_held,
            l.deadline_misses
        );
    }
    if let Some(p) = &s.physics {
        let m = &p.main;
        println!(
            "  physics ({}, {} control, human {}): robot fell {}, max tilt {:.2} deg, foot slip {:.4} m, CoP at a sole edge in {} ticks, human fell {}, pole drop {:.3} m",
            p.engine,
            p.control,
            p.human,
            m.robot_fell,
            m.robot_max_tilt_deg,
            m.foot_slip_m,
            m.robot_cop_at_edge_ticks,
            m.human_fell,
            m.pole_drop_m
        );
        println!(
            "  grasp force measured vs QP: rms {:.2} N, max {:.2} N; physics {:.0} us per tick (median); {:.1}x real time",
            m.grasp_force_error_n.rms,
            m.grasp_force_error_n.max,
            m.physics_step_us.median,
            m.real_time_factor
        );
        for (k, c) in &p.controls {
            println!(
                "  control {k}: robot fell {}{}, max tilt {:.1} deg, human fell {}",
                c.robot_fell,
                if c.robot_fell {
                    format!(" at {:.2} s", c.robot_fell_at_s)
                } else {
                    String::new()
                },
                c.robot_max_tilt_deg,
                c.human_fell
            );
        }
    }
    for n in &s.notes {
        println!("  note: {n}");
    }
    println!(
        "  wrote {}/summary.json, log.csv, {}",
        out.display(),
        s.plots.join(", ")
    );
}

/// The report's hand-tracking line: the cascaded comparison's figure only when the run has one (a live run
/// runs one method, a file run of the single MRQP compares with the cascade).
pub fn tracking_line(s: &Summary) -> String {
    let cascaded = s
        .cascaded
        .as_ref()
        .map_or(String::new(), |c| format!(", cascaded {:.4} m", c.hands_max));
    format!(
        "  human hand tracking max: asked method {:.4} m{cascaded}; pole travel {:.3} m; mirror max {:.3} m",
        s.human_tracking_error_m.hands_max, s.pole_lateral_travel_m, s.robot_mirror_error_m.max
    )
}

/// One controller at one lean scale.
#[derive(Clone, Debug, Serialize)]
pub struct SweepCell {
    /// Robot standing at the end.
    pub robot_standing: bool,
    /// Human standing at the end.
    pub human_standing: bool,
    /// Ran the whole take.
    pub completed: bool,
    /// Smallest margin of the simulated human's CoM in its support polygon (m; negative: outside).
    pub human_com_margin_min_m: f64,
    /// Largest robot base tilt (deg).
    pub robot_max_tilt_deg: f64,
    /// Why the run stopped, if it did.
    pub stopped: Option<String>,
}

/// One lean scale of the sweep.
#[derive(Clone, Debug, Serialize)]
pub struct SweepRow {
    /// The take's motion scale.
    pub lean_scale: f64,
    /// By controller: `mrqp` (the whole-body MRQP), `hand_target` (unaware of the human's dynamics),
    /// `hold_posture` (PD holding the first posture).
    pub cells: std::collections::BTreeMap<String, SweepCell>,
}

fn cell(r: &RunResult) -> SweepCell {
    let p = physics_run(r, "", f64::NAN);
    let measured = r.ticks.iter().any(|t| t.physics.is_some());
    SweepCell {
        robot_standing: !p.robot_fell,
        human_standing: !p.human_fell && r.stopped.is_none(),
        completed: r.stopped.is_none(),
        human_com_margin_min_m: r
            .ticks
            .iter()
            .map(|t| t.human_margin)
            .fold(f64::INFINITY, f64::min),
        robot_max_tilt_deg: if measured { p.robot_max_tilt_deg } else { 0.0 },
        stopped: p
            .stopped
            .or_else(|| (!measured).then(|| "no physics measurements".to_string())),
    }
}

/// Runs the lean sweep: for each scale, the MRQP, the hand-target comparison and the hold-posture control
/// under `opts.physics`; writes `sweep.json`, `sweep.md` and per scale `replay_<scale>.html` (the three runs in
/// one 3D replay) into `out_dir` and returns the rows.
pub fn sweep(opts: &RunOptions, scales: &[f64], out_dir: &Path) -> Result<Vec<SweepRow>> {
    std::fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let physics = opts
        .physics
        .clone()
        .context("the sweep needs a physics engine (--sim mujoco)")?;
    let mut rows = Vec::new();
    for &scale in scales {
        let mut cells = std::collections::BTreeMap::new();
        let (mut runs, mut logs, mut main_opts) = (Vec::new(), Vec::new(), None);
        for (key, method, policy) in [
            ("mrqp", opts.method, RobotPolicy::Controlled),
            ("hand_target", Method::HandTarget, RobotPolicy::Controlled),
            ("hold_posture", opts.method, RobotPolicy::HoldPosture),
        ] {
            let mut p = physics.clone();
            p.policy = policy;
            let o = RunOptions {
                method,
                lean_scale: scale,
                physics: Some(p),
                progress: false,
                ..opts.clone()
            };
            let log = out_dir.join(format!("log_{key}_{scale}.csv"));
            let r = run(&o, Some(&log)).with_context(|| format!("lean scale {scale}, {key}"))?;
            let c = cell(&r);
            println!(
                "  lean x{scale:<5} {key:<13} robot {} human {} (human CoM margin min {:+.3} m, robot tilt {:.1} deg){}",
                if c.robot_standing { "standing" } else { "FELL    " },
                if c.human_standing {
                    "standing"
                } else {
                    "FELL/NOT FOLLOWED"
                },
                c.human_com_margin_min_m,
                c.robot_max_tilt_deg,
                c.stopped.as_ref().map(|s| format!(": {s}")).unwrap_or_default()
            );
            cells.insert(key.to_string(), c);
            main_opts.get_or_insert(o);
            runs.push(r);
            logs.push(log);
        }
        // The scale's three runs in one 3D replay (the MRQP's, the others toggled into its scene).
        let page = out_dir.join(format!("replay_{scale}.html"));
        if let Some(o) = &main_opts
            && let Err(e) = write_replay_page(o, &page, &runs, &logs, None)
        {
            println!("  lean x{scale}: {} not written: {e}", page.display());
        }
        rows.push(SweepRow {
            lean_scale: scale,
            cells,
        });
    }
    let json = serde_json::to_string_pretty(&rows).context("serialising the sweep")?;
    // Each file appears complete or not at all (a temporary name, renamed when written).
    mrqp_scenario::report::write_atomic(out_dir.join("sweep.json"), (json + "\n").as_bytes())
        .context("writing sweep.json")?;
    mrqp_scenario::report::write_atomic(
        out_dir.join("sweep.md"),
        sweep_table(&rows, opts, &physics).as_bytes(),
    )
    .context("writing sweep.md")?;
    Ok(rows)
}

/// The sweep as a Markdown table, with the largest scale each controller survives (robot and human both
/// standing through the whole take).
pub fn sweep_table(rows: &[SweepRow], opts: &RunOptions, p: &Physics) -> String {
    let keys = ["mrqp", "hand_target", "hold_posture"];
    let mut t = format!(
        "Lean sweep: {} ({} method, {} Hz), {} control, human {}, {}.\n\n| lean scale |",
        opts.scenario,
        opts.method.name(),
        opts.rate_hz,
        p.control.name(),
        p.human.name(),
        p.name
    );
    for k in keys {
        t.push_str(&format!(" {k} |"));
    }
    t.push_str(" human CoM margin min (m, mrqp run) |\n|---|---|---|---|---|\n");
    for r in rows {
        t.push_str(&format!("| {} |", r.lean_scale));
        for k in keys {
            let c = &r.cells[k];
            let v = match (c.robot_standing, c.human_standing && c.completed) {
                (true, true) => "both stand",
                (false, _) => "robot falls",
                (true, false) => "human falls / not followed",
            };
            t.push_str(&format!(" {v} |"));
        }
        t.push_str(&format!(" {:+.3} |\n", r.cells["mrqp"].human_com_margin_min_m));
    }
    t.push_str("\nLargest lean scale survived (robot and human standing through the take):\n\n");
    for k in keys {
        let best = rows
            .iter()
            .filter(|r| {
                let c = &r.cells[k];
                c.robot_standing && c.human_standing && c.completed
            })
            .map(|r| r.lean_scale)
            .fold(f64::NAN, f64::max);
        t.push_str(&format!(
            "- {k}: {}\n",
            if best.is_finite() {
                format!("{best}")
            } else {
                "none of the scales tried".to_string()
            }
        ));
    }
    t
}
