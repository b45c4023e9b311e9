//! `RunOptions::dump_qp`: a run with the dump gives the same ticks as without it; the dump holds every
//! (k-th) tick of both stages of a cascade; its force maps reproduce the run's grip force; its problems are
//! the ones solved (a fresh active-set backend finds the dumped solution, and a changed problem does not).

#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use mrqp_qp::dump::{QpDumpReader, QpRecord, Stage};
use mrqp_qp::{ActiveSetBackend, ActiveSetSettings, QpBackend};
use mrqp_scenario::run::{Method, QpDumpOptions, RunOptions, RunResult, run};

fn options(seconds: f64, dump: Option<QpDumpOptions>) -> RunOptions {
    let root = mrqp_test_support::workspace_root();
    RunOptions {
        method: Method::Cascaded,
        height_m: Some(1.75),
        max_motion_s: Some(seconds),
        dump_qp: dump,
        ..RunOptions::new(
            "pole-placement",
            mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}")),
            root.join("fixtures/mocap/pole-placement.mvnx"),
        )
    }
}

/// The ticks without their wall times.
fn ticks(r: &RunResult) -> Vec<String> {
    r.ticks
        .iter()
        .map(|t| {
            let mut t = t.clone();
            t.step_us = 0.0;
            format!("{t:?}")
        })
        .collect()
}

fn read(dir: &Path) -> (String, Vec<QpRecord>) {
    let path: PathBuf = dir.join("qp.dump");
    let mut r = QpDumpReader::new(&path, BufReader::new(File::open(&path).unwrap())).unwrap();
    let meta = r.meta().to_string();
    (meta, r.read_all().unwrap())
}

#[test]
fn the_dump_changes_nothing_and_holds_every_solve() {
    let dir = tempfile::tempdir().unwrap();
    let plain = run(&options(0.3, None), None).unwrap();
    let dumped = run(&options(0.3, Some(QpDumpOptions::new(dir.path(), 1))), None).unwrap();
    assert!(plain.stopped.is_none() && dumped.stopped.is_none());
    assert_eq!(ticks(&plain), ticks(&dumped), "the dump changed the run");
    assert!(!dir.path().join("qp.dump.partial").exists());

    let (meta, recs) = read(dir.path());
    let meta: serde_json::Value = serde_json::from_str(&meta).unwrap();
    assert_eq!(meta["method"], "cascaded");
    let n = plain.ticks.len();
    assert_eq!(recs.len(), 2 * n, "one first-stage and one main record per tick");
    for (k, pair) in recs.chunks(2).enumerate() {
        assert_eq!((pair[0].tick, pair[0].stage), (k as u64, Stage::First));
        assert_eq!((pair[1].tick, pair[1].stage), (k as u64, Stage::Main));
    }
    // The force map: the right grip's force along x is the run's `right_hand_fx`, at every grasping tick.
    let mut checked = 0;
    for (r, t) in recs.iter().filter(|r| r.stage == Stage::Main).zip(&plain.ticks) {
        let grip = r
            .contacts
            .iter()
            .find(|c| c.name == "robot_right_grip")
            .expect("grip contact");
        let lam = &r.solution.x[grip.offset..grip.offset + grip.size];
        let fx: f64 = grip.point_forces(lam).iter().map(|f| f[0]).sum();
        assert!(
            (fx - t.right_hand_fx).abs() <= 1e-9 * (1.0 + fx.abs()),
            "tick {}: {fx} vs {}",
            r.tick,
            t.right_hand_fx
        );
        if t.grasp && fx.abs() > 1.0 {
            checked += 1;
        }
    }
    assert!(checked > 10, "only {checked} ticks with a grip force");
    // Negative control: another tick's force does not match.
    let mains: Vec<&QpRecord> = recs.iter().filter(|r| r.stage == Stage::Main).collect();
    let last = mains.len() - 1;
    let grip = mains[last]
        .contacts
        .iter()
        .find(|c| c.name == "robot_right_grip")
        .unwrap();
    let other = &mains[last - 40].solution.x[grip.offset..grip.offset + grip.size];
    let fx: f64 = grip.point_forces(other).iter().map(|f| f[0]).sum();
    assert!(
        (fx - plain.ticks[last].right_hand_fx).abs() > 1e-3,
        "forces of ticks 40 apart are equal"
    );

    // The dumped problem is the one solved: a fresh backend finds the dumped x; a changed g does not.
    let r = mains[last];
    let mut b = ActiveSetBackend::new(ActiveSetSettings::default()).unwrap();
    b.setup(r.problem.dims()).unwrap();
    let mut x = vec![0.0; r.problem.dims().n];
    assert!(b.solve(&r.problem, &mut x).status.is_solved());
    let diff = x
        .iter()
        .zip(&r.solution.x)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let scale = r.solution.x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    assert!(
        diff <= 1e-6 * scale,
        "cold re-solve differs by {diff} (scale {scale})"
    );
    let mut p = r.problem.clone();
    for g in p.gradient_mut() {
        *g *= 1.5;
    }
    b.reset_warm_start();
    b.solve(&p, &mut x);
    let diff = x
        .iter()
        .zip(&r.solution.x)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff > 1e-3 * scale, "a changed problem gives the dumped x");
    // The dumped answer is KKT: residuals as the run reported them.
    assert!(
        r.solution.primal_residual < 1e-6 && r.solution.dual_residual < 1e-6,
        "{:?}",
        (r.solution.primal_residual, r.solution.dual_residual)
    );
}

#[test]
fn dump_every_k_keeps_every_kth_tick() {
    let dir = tempfile::tempdir().unwrap();
    let res = run(&options(0.1, Some(QpDumpOptions::new(dir.path(), 7))), None).unwrap();
    let (_, recs) = read(dir.path());
    let n = res.ticks.len();
    assert_eq!(recs.len(), 2 * n.div_ceil(7));
    assert!(recs.iter().all(|r| r.tick % 7 == 0));
}

#[test]
fn dump_every_zero_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let e = run(&options(0.1, Some(QpDumpOptions::new(dir.path(), 0))), None).unwrap_err();
    assert!(e.to_string().contains("--dump-every"), "{e}");
}
