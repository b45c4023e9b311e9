//! The QP dump: written then read back equal to the bit (whole-body-like QPs solved by the active set, a
//! cone problem with ±∞ sides and −0.0), and its negative controls: a truncated stream, a flipped byte, a
//! wrong magic and version each give a typed error naming the file, the record and the tick.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp_qp::dump::{
    self, DumpContact, DumpError, DumpSolution, QpDumpReader, QpDumpWriter, QpRecord, Stage,
};
use mrqp_qp::testing::{WholeBodyForm, WholeBodyModel};
use mrqp_qp::{ActiveSetBackend, ActiveSetSettings, QpBackend, QpDims, QpProblem};

const FILE: &str = "run/qp.dump";

/// A few ticks of the three-entity whole-body-like QP, solved warm by the active set, as records.
fn records() -> Vec<QpRecord> {
    let model = WholeBodyModel::multi_robot(WholeBodyForm::TorquesEliminated, 7, false);
    let dims = model.dims();
    let mut backend = ActiveSetBackend::new(ActiveSetSettings::default()).unwrap();
    backend.setup(dims).unwrap();
    let mut problem = QpProblem::new(dims);
    let mut out = Vec::new();
    for tick in 0..4 {
        model.fill(&mut problem, tick);
        let mut x = vec![0.0; dims.n];
        let r = backend.solve(&problem, &mut x);
        assert!(r.status.is_solved());
        let contacts = vec![DumpContact {
            name: "left_foot".into(),
            offset: dims.n - 8,
            size: 8,
            n_points: 2,
            active: tick % 2 == 0,
            force_map: (0..24).map(|i| (i as f64 * 0.37).sin()).collect(),
        }];
        out.push(QpRecord {
            tick: tick as u64,
            time_s: tick as f64 * 1e-3,
            stage: if tick == 1 { Stage::First } else { Stage::Main },
            problem: problem.clone(),
            solution: DumpSolution {
                status: r.status,
                iterations: r.iterations,
                solve_time_ns: r.solve_time.as_nanos() as u64,
                objective: r.objective,
                primal_residual: r.primal_residual,
                dual_residual: r.dual_residual,
                x,
                multipliers: backend.multipliers().clone(),
                working_set: backend.working_set().to_vec(),
            },
            contacts,
        });
    }
    // A cone problem: infinite sides, a negative zero, NaN objective (no solution).
    let dims = QpDims::new(3, 1, 2).with_soc(3);
    let mut p = QpProblem::with_soc(dims, &[3]);
    p.hessian_mut()[(0, 0)] = 2.0;
    p.hessian_mut()[(1, 0)] = -0.0;
    p.hessian_mut()[(0, 1)] = -0.0;
    p.eq_matrix_mut()[(0, 2)] = 1.5;
    p.ineq_matrix_mut()[(1, 1)] = -3.0;
    p.ineq_lower_mut()[1] = -1.0;
    p.upper_bounds_mut()[2] = 4.0;
    p.soc_matrix_mut()[(0, 2)] = 1.0;
    p.soc_offset_mut()[1] = 0.25;
    let mut m = mrqp_qp::Multipliers::new(dims);
    m.all_parts_mut().3[0] = 0.5;
    out.push(QpRecord {
        tick: 99,
        time_s: 0.099,
        stage: Stage::Main,
        problem: p,
        solution: DumpSolution {
            status: mrqp_qp::SolveStatus::MaxIterations,
            iterations: 200,
            solve_time_ns: 12_345,
            objective: f64::NAN,
            primal_residual: f64::INFINITY,
            dual_residual: 1e-3,
            x: vec![1.0, -0.0, f64::MIN_POSITIVE],
            multipliers: m,
            working_set: Vec::new(),
        },
        contacts: Vec::new(),
    });
    out
}

fn write(records: &[QpRecord]) -> Vec<u8> {
    let mut w = QpDumpWriter::create(FILE, Vec::new(), r#"{"scenario":"test"}"#).unwrap();
    for r in records {
        w.write(r).unwrap();
    }
    w.finish().unwrap()
}

fn read(bytes: &[u8]) -> Result<Vec<QpRecord>, DumpError> {
    QpDumpReader::new(FILE, bytes)?.read_all()
}

#[test]
fn round_trip_is_bit_exact() {
    let recs = records();
    assert!(
        !recs[0].solution.working_set.is_empty(),
        "the active set kept a working set"
    );
    let bytes = write(&recs);
    let mut reader = QpDumpReader::new(FILE, bytes.as_slice()).unwrap();
    assert_eq!(reader.meta(), r#"{"scenario":"test"}"#);
    let back = reader.read_all().unwrap();
    assert_eq!(back.len(), recs.len());
    for (a, b) in recs.iter().zip(&back) {
        assert!(a == b, "record of tick {} differs after the round trip", a.tick);
    }
    // The equality really compares bits: one changed ulp is a difference.
    let mut changed = back[2].clone();
    let v = changed.problem.gradient()[5];
    changed.problem.gradient_mut()[5] = f64::from_bits(v.to_bits() + 1);
    assert!(changed != recs[2]);
    let mut changed = back[4].clone();
    changed.problem.hessian_mut()[(1, 0)] = 0.0;
    assert!(changed != recs[4], "-0.0 and +0.0 are different bits");
    // The whole-body QP is sparse: the record is far below the dense size.
    let n = recs[0].problem.dims().n;
    let dense = 8 * n * n;
    assert!(
        bytes.len() / 5 < dense / 2,
        "{} bytes for 5 records, dense H alone {dense}",
        bytes.len()
    );
}

#[test]
fn force_map_gives_point_forces() {
    let c = DumpContact {
        name: "c".into(),
        offset: 0,
        size: 4,
        n_points: 2,
        active: true,
        force_map: vec![1., 0., 0., 0., 1., 0., 0., 0., 1., 1., 1., 1.],
    };
    let f = c.point_forces(&[2.0, 3.0, 4.0, 5.0]);
    assert_eq!(f, vec![[2.0, 3.0, 0.0], [5.0, 5.0, 9.0]]);
}

fn message(e: &DumpError) -> String {
    e.to_string()
}

#[test]
fn truncated_stream_names_file_record_and_tick() {
    let recs = records();
    let bytes = write(&recs);
    let whole = read(&bytes).unwrap().len();
    assert_eq!(whole, recs.len());
    // Cut inside the third record's body (after its tick was written).
    let mut offsets = vec![];
    let mut at = 20 + r#"{"scenario":"test"}"#.len();
    for _ in 0..recs.len() {
        offsets.push(at);
        let len = u32::from_le_bytes(bytes[at + 4..at + 8].try_into().unwrap()) as usize;
        at += 12 + len;
    }
    assert_eq!(at, bytes.len());
    let cut = offsets[2] + 100;
    let e = read(&bytes[..cut]).unwrap_err();
    match &e {
        DumpError::Truncated { record, tick, .. } => {
            assert_eq!((*record, *tick), (2, Some(2)));
        }
        other => panic!("expected Truncated, got {other:?}"),
    }
    let msg = message(&e);
    assert!(
        msg.contains("run/qp.dump") && msg.contains("record 2") && msg.contains("tick 2"),
        "{msg}"
    );
    // Cut in the middle of a record header, and in the file header.
    assert!(matches!(
        read(&bytes[..offsets[1] + 3]),
        Err(DumpError::Truncated {
            record: 1,
            tick: None,
            ..
        })
    ));
    assert!(matches!(read(&bytes[..10]), Err(DumpError::Truncated { .. })));
}

#[test]
fn corrupted_byte_is_caught_by_the_checksum() {
    let recs = records();
    let mut bytes = write(&recs);
    let first = 20 + r#"{"scenario":"test"}"#.len();
    let len0 = u32::from_le_bytes(bytes[first + 4..first + 8].try_into().unwrap()) as usize;
    let second = first + 12 + len0;
    // A flipped bit in a value of record 1 (not its tick).
    bytes[second + 8 + 500] ^= 0x10;
    let e = read(&bytes).unwrap_err();
    match &e {
        DumpError::Corrupted {
            record, tick, what, ..
        } => {
            assert_eq!((*record, *tick), (1, Some(1)));
            assert!(what.contains("checksum"), "{what}");
        }
        other => panic!("expected Corrupted, got {other:?}"),
    }
    assert!(
        message(&e).contains("run/qp.dump: record 1 (tick 1)"),
        "{}",
        message(&e)
    );
    // A wrong record magic.
    let mut bytes = write(&recs);
    bytes[second] = b'X';
    assert!(matches!(
        read(&bytes),
        Err(DumpError::Corrupted { record: 1, .. })
    ));
}

#[test]
fn not_a_dump_and_wrong_version() {
    let mut bytes = write(&records());
    bytes[0] = b'X';
    assert!(matches!(read(&bytes), Err(DumpError::NotADump { .. })));
    let mut bytes = write(&records());
    bytes[8] = 9;
    assert!(matches!(read(&bytes), Err(DumpError::Version { found: 9, .. })));
}

#[test]
fn inconsistent_record_is_refused_by_the_writer() {
    let mut recs = records();
    recs[0].solution.x.pop();
    let mut w = QpDumpWriter::create(FILE, Vec::new(), "").unwrap();
    let e = w.write(&recs[0]).unwrap_err();
    assert!(matches!(e, DumpError::Inconsistent { what: "x", .. }), "{e:?}");
}

#[test]
fn crc32_matches_zlib() {
    // zlib.crc32(b"123456789") == 0xCBF43926 (the CRC-32/IEEE check value).
    assert_eq!(dump::crc32(b"123456789"), 0xCBF4_3926);
}
