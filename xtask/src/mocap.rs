//! `cargo xtask mocap info FILE`, `mocap angles FILE --out FILE.csv` and `mocap retarget`: thin wrappers over
//! `mrqp_mocap::info` (the summary, streamed), the joint-angle CSV writers and the retargeting CSV writer.
//! The CSV files are written under a temporary name and renamed when complete: a take that fails half way
//! leaves no partial CSV.

use std::io::BufWriter;
use std::path::Path;

use anyhow::{Context, Result};
use mrqp_mocap::MvnxReader;
use mrqp_mocap::info::{FileFormat, detect_format, read_any};
use mrqp_scenario::report::StagedFile;

/// `cargo xtask mocap info FILE`: prints the summary of an MVNX or BVH file.
pub fn info(file: &Path) -> Result<()> {
    // MocapError's text already reads `file:line (frame f): problem`.
    let info = mrqp_mocap::info(file)?;
    println!("{info}");
    Ok(())
}

/// `cargo xtask mocap check FILE [--height M]`: reads the take as the scenarios do
/// ([`mrqp_mocap::read_take`]) and prints [`mrqp_mocap::check::check_take`]'s report; returns whether the take
/// can drive a scenario.
pub fn check(file: &Path, height_m: Option<f64>) -> Result<bool> {
    let clip = mrqp_mocap::read_take(file, &mrqp_mocap::TakeOptions::default())?;
    let report = mrqp_mocap::check::check_take(&clip, height_m);
    let verdict = if report.can_drive() {
        "can drive a scenario"
    } else {
        "cannot drive a scenario"
    };
    println!("mocap check {}: {verdict}", file.display());
    println!(
        "  {} frames at {} Hz, pelvis {:.3} m, lowest foot point {:.3} m",
        report.frames, report.frame_rate_hz, report.pelvis_height_m, report.lowest_foot_m
    );
    for i in &report.issues {
        let s = match i.severity {
            mrqp_mocap::check::Severity::Warning => "warning",
            _ => "cannot serve",
        };
        println!("  {s}: {}", i.message);
    }
    Ok(report.can_drive())
}

/// `cargo xtask mocap stream FILE --to ADDR ...`: plays the take ([`mrqp_mocap::read_take`]) as MVN's
/// network stream in real time ([`mrqp_mocap::stream::play`]) and prints what was sent.
pub fn stream(file: &Path, to: std::net::SocketAddr, opts: &mrqp_mocap::stream::PlayOptions) -> Result<()> {
    let clip = mrqp_mocap::read_take(file, &mrqp_mocap::TakeOptions::default())?;
    println!(
        "mocap stream {} -> udp://{to} ({} frames)",
        file.display(),
        clip.frames.len()
    );
    let s = mrqp_mocap::stream::play(&clip, to, opts, None)?;
    println!(
        "  {} poses, {} datagrams sent, {} dropped, {} garbage, {} duplicates, {} reordered",
        s.samples, s.sent, s.dropped, s.garbage, s.duplicates, s.reordered
    );
    Ok(())
}

/// `cargo xtask mocap angles FILE --out FILE.csv`: MVN's joint angles of every normal frame, as CSV; returns
/// the number of rows. MVNX files are streamed; a BVH file (MVN skeleton) is read whole.
pub fn angles(file: &Path, out: &Path) -> Result<usize> {
    let format = detect_format(file)?;
    let staged = StagedFile::new(out)?;
    let writing = || format!("writing {}", out.display());
    let rows = match format {
        FileFormat::Mvnx => {
            let mut reader = MvnxReader::open(file)?;
            let csv = BufWriter::new(staged.create()?);
            mrqp_mocap::write_angles_csv_streaming(&mut reader, csv).with_context(writing)?
        }
        FileFormat::Bvh => {
            let clip = read_any(file)?;
            mrqp_mocap::write_angles_csv(&clip, BufWriter::new(staged.create()?)).with_context(writing)?;
            clip.frames.len()
        }
    };
    staged.commit()?;
    println!(
        "mocap angles: {} -> {} ({rows} frames)",
        file.display(),
        out.display()
    );
    Ok(rows)
}

/// `cargo xtask mocap retarget FILE --height H --mass M --rate HZ --out q.csv`: the joint trajectory of the
/// generated human model following the recording, resampled at `rate` Hz; returns the number of rows.
pub fn retarget(
    file: &Path,
    height: f64,
    mass: f64,
    sex: mrqp_human::Sex,
    rate: f64,
    out: &Path,
) -> Result<usize> {
    let params = mrqp_human::HumanParams::new(height, mass, sex);
    let staged = StagedFile::new(out)?;
    let rows = mrqp_mocap::retarget::retarget_to_csv(file, &params, rate, staged.create()?)?;
    staged.commit()?;
    println!(
        "mocap retarget: {} -> {} ({rows} samples at {rate} Hz)",
        file.display(),
        out.display()
    );
    Ok(rows)
}
