#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions
//! The reporting layer: CSV round trip, statistics, summary JSON, plots, whole-or-nothing files, the
//! command lines' error chains and ranges, the log's joint-named columns.

use std::collections::BTreeSet;
use std::fs;
use std::path::Path;

use mrqp_scenario::report::{
    Comparison, CsvLog, Figure, GroundPath, GroundPolygon, LinePlot, MaxRms, Method, MinMean, Progress,
    PullForce, Range, ReportError, StagedFile, Stats, StepTime, Summary, TopPanel, TopView, Tracking,
    error_chain, grasp_force_max_steps, max_step, quantile, read_columns, read_summary, state_columns,
    write_atomic, write_figure, write_summary, write_top_view,
};

/// Splits one CSV line into cells (RFC 4180 quoting; no embedded newlines in these tests).
fn parse_line(line: &str) -> Vec<String> {
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (false, ',') => cells.push(std::mem::take(&mut cell)),
            (false, '"') => quoted = true,
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                cell.push('"');
            }
            (true, '"') => quoted = false,
            (_, c) => cell.push(c),
        }
    }
    cells.push(cell);
    cells
}

/// Deterministic awkward doubles: subnormals, extremes, negative zero, non-finite, and a bit-pattern walk.
fn awkward_doubles() -> Vec<f64> {
    let mut v = vec![
        0.0,
        -0.0,
        1.0,
        -1.5,
        0.1,
        1.0 / 3.0,
        std::f64::consts::PI,
        1e-7,
        1e21,
        1e300,
        -2.5e-308,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        f64::MIN,
        f64::EPSILON,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    let mut bits: u64 = 0x9E37_79B9_7F4A_7C15;
    for _ in 0..200 {
        bits = bits
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let x = f64::from_bits(bits);
        if !x.is_nan() {
            v.push(x);
        }
    }
    v
}

#[test]
fn csv_round_trip_is_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    let header = ["t_s", "value", "tick", "label"];
    let xs = awkward_doubles();
    let labels = ["plain", "with,comma", "with \"quote\"", " padded ", ""];
    let mut log = CsvLog::create(&path, &header).unwrap();
    assert_eq!(log.columns(), 4);
    for (i, &x) in xs.iter().enumerate() {
        log.push_f64(i as f64 * 0.005)
            .push_f64(x)
            .push_u64(u64::MAX - i as u64)
            .push_str(labels[i % labels.len()]);
        log.end_row().unwrap();
    }
    assert_eq!(log.rows(), xs.len() as u64);
    let written = log.finish().unwrap();
    assert_eq!(written, path);

    let text = fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(parse_line(lines.next().unwrap()), header);
    let mut n = 0;
    for (i, line) in lines.enumerate() {
        let cells = parse_line(line);
        assert_eq!(cells.len(), 4, "line {i}: {line}");
        assert_eq!(
            cells[0].parse::<f64>().unwrap().to_bits(),
            (i as f64 * 0.005).to_bits()
        );
        let back: f64 = cells[1].parse().unwrap();
        if xs[i].is_nan() {
            assert!(back.is_nan());
        } else {
            assert_eq!(back.to_bits(), xs[i].to_bits(), "{} read back as {back}", xs[i]);
        }
        assert_eq!(cells[2].parse::<u64>().unwrap(), u64::MAX - i as u64);
        assert_eq!(cells[3], labels[i % labels.len()]);
        n += 1;
    }
    assert_eq!(n, xs.len());
}

#[test]
fn csv_wrong_cell_count_is_an_error_and_the_row_is_discarded() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("short.csv");
    let mut log = CsvLog::create(&path, &["a".to_string(), "b".to_string()]).unwrap();
    log.push_f64(1.0);
    match log.end_row() {
        Err(ReportError::RowLength {
            path: p,
            row,
            expected,
            got,
        }) => {
            assert_eq!((p.as_path(), row, expected, got), (path.as_path(), 0, 2, 1));
        }
        other => panic!("expected RowLength, got {other:?}"),
    }
    log.push_f64(1.0).push_f64(2.0).push_f64(3.0);
    let err = log.end_row().unwrap_err();
    assert!(err.to_string().contains("short.csv"), "{err}");
    assert!(err.to_string().contains("hint"), "{err}");
    log.push_f64(4.0).push_f64(5.0);
    log.end_row().unwrap();
    log.flush().unwrap();
    assert!(!path.exists(), "the log appears only once finished");
    log.finish().unwrap();
    assert_eq!(fs::read_to_string(&path).unwrap(), "a,b\n4.0,5.0\n");
}

#[test]
fn csv_errors_name_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no_such_dir").join("log.csv");
    let err = CsvLog::create(&missing, &["a"]).unwrap_err();
    assert!(matches!(err, ReportError::Io { .. }));
    assert!(err.to_string().contains("no_such_dir"), "{err}");
    let empty: [&str; 0] = [];
    assert!(matches!(
        CsvLog::create(dir.path().join("e.csv"), &empty),
        Err(ReportError::InvalidInput { .. })
    ));
}

#[test]
fn csv_large_log() {
    // 10k rows × 400 columns; timed loosely (debug-ish test profile), the point is that it completes.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.csv");
    let header: Vec<String> = (0..400).map(|i| format!("c{i}")).collect();
    let mut log = CsvLog::create(&path, &header).unwrap();
    let row: Vec<f64> = (0..400).map(|i| (i as f64).sin() * 1e-3).collect();
    let start = std::time::Instant::now();
    for _ in 0..10_000 {
        log.push_f64s(&row).end_row().unwrap();
    }
    log.finish().unwrap();
    let elapsed = start.elapsed();
    let size = fs::metadata(&path).unwrap().len();
    assert!(size > 10_000 * 400 * 2, "{size} bytes");
    eprintln!("10k x 400 CSV: {elapsed:?}, {size} bytes");
}

#[test]
fn stats_on_known_data() {
    let s = Stats::of(&[3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0]);
    assert_eq!(s.count, 8);
    assert_eq!(s.nan_count, 0);
    assert_eq!((s.min, s.max), (1.0, 9.0));
    assert!((s.mean - 31.0 / 8.0).abs() < 1e-15);
    assert!((s.rms - (173.0f64 / 8.0).sqrt()).abs() < 1e-15);
    // Sorted: 1 1 2 3 4 5 6 9; median = (3 + 4) / 2; p99: h = 7 * 0.99 = 6.93 -> 6 + 0.93 * 3.
    assert_eq!(s.median, 3.5);
    assert!((s.p99 - 8.79).abs() < 1e-12, "{}", s.p99);

    // 0..=100: every percentile is its own value.
    let v: Vec<f64> = (0..=100).map(f64::from).collect();
    let s = Stats::of(&v);
    assert_eq!((s.median, s.p99), (50.0, 99.0));
    assert_eq!(quantile(&v, 0.25), 25.0);

    let one = Stats::of(&[2.5]);
    assert_eq!(
        (one.min, one.max, one.median, one.p99, one.rms),
        (2.5, 2.5, 2.5, 2.5, 2.5)
    );
}

#[test]
fn stats_skip_nan_and_handle_empty_input() {
    let s = Stats::of(&[f64::NAN, 2.0, f64::NAN, 4.0]);
    assert_eq!(
        (s.count, s.nan_count, s.min, s.max, s.mean, s.median),
        (2, 2, 2.0, 4.0, 3.0, 3.0)
    );
    let e = Stats::of(&[]);
    assert_eq!((e.count, e.nan_count), (0, 0));
    assert!(e.min.is_nan() && e.max.is_nan() && e.mean.is_nan() && e.rms.is_nan());
    assert!(e.median.is_nan() && e.p99.is_nan());
    assert!(Stats::of(&[f64::NAN]).max.is_nan());
    assert!(matches!(
        Stats::try_of(&[]),
        Err(ReportError::InvalidInput { .. })
    ));
    assert!(matches!(
        Stats::try_of(&[1.0, f64::NAN]),
        Err(ReportError::InvalidInput { .. })
    ));
    assert_eq!(Stats::try_of(&[1.0, 3.0]).unwrap().mean, 2.0);
    let inf = Stats::of(&[1.0, f64::INFINITY, f64::INFINITY]);
    assert_eq!(
        (inf.max, inf.median, inf.p99),
        (f64::INFINITY, f64::INFINITY, f64::INFINITY)
    );
}

fn sample_summary() -> Summary {
    let mut s = Summary::new("balance_assistance", Method::Single);
    s.control_rate_hz = 200.0;
    s.duration_s = 12.0;
    s.ticks = 2400;
    s.qp_failures = 1;
    s.step_time_us = StepTime::from_us(&[800.0, 900.0, 1000.0, 5000.0]);
    s.human_tracking_error_m = Tracking::from_errors(&[0.01, 0.02], &[0.005, 0.004]);
    s.cascaded = Some(Tracking::from_errors(&[0.03], &[0.01]));
    s.robot_com_margin_m = MinMean::of(&[0.05, 0.07]);
    s.human_com_margin_m = MinMean::of(&[0.02, -0.03]);
    s.robot_pull_force_n = PullForce::from_series(&[5.0, 20.0, 30.0], &[false, true, true]);
    s.robot_com_backward_shift_m = 0.04;
    s.pole_lateral_travel_m = f64::NAN;
    s.robot_mirror_error_m = MaxRms::of(&[0.01, 0.02]);
    s.grasp_force_max_step_n = [
        ("robot_right_grip".to_string(), 0.4),
        ("robot_left_grip".to_string(), f64::NAN),
    ]
    .into_iter()
    .collect();
    s.plots = vec!["fig4.png".into(), "fig4.svg".into()];
    s.comparison = Some(Comparison {
        description: "robot unaware of the human's whole-body dynamics".into(),
        metrics: [
            ("human_com_margin_min_m".to_string(), -0.08),
            ("nan_metric".to_string(), f64::NAN),
        ]
        .into_iter()
        .collect(),
    });
    s.notes = vec!["synthetic motion".into()];
    s
}

fn keys(v: &serde_json::Value) -> BTreeSet<String> {
    v.as_object().unwrap().keys().cloned().collect()
}

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| s.to_string()).collect()
}

#[test]
fn summary_json_has_exactly_the_required_keys_and_the_collision_clearance() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("summary.json");
    for summary in [
        sample_summary(),
        Summary::new("symmetric_placement", Method::Cascaded),
    ] {
        write_summary(&path, &summary).unwrap();
        let text = fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("{\n  \""), "pretty-printed: {text}");
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(
            keys(&v),
            set(&[
                "scenario",
                "method",
                "control_rate_hz",
                "duration_s",
                "ticks",
                "qp_failures",
                "step_time_us",
                "human_tracking_error_m",
                "cascaded",
                "robot_com_margin_m",
                "human_com_margin_m",
                "robot_pull_force_both_hands_n",
                "robot_com_backward_shift_m",
                "pole_lateral_travel_m",
                "robot_mirror_error_worst_hand_m",
                "robot_human_min_distance_m",
                "grasp_force_max_step_n",
                "plots",
                "comparison",
                "physics",
                "notes",
            ])
        );
        assert_eq!(keys(&v["step_time_us"]), set(&["median", "p99", "max"]));
        let tracking = set(&["worst_hand_max", "worst_hand_rms", "com_max", "com_rms"]);
        assert_eq!(keys(&v["human_tracking_error_m"]), tracking);
        if !v["cascaded"].is_null() {
            assert_eq!(keys(&v["cascaded"]), tracking);
        }
        assert_eq!(keys(&v["robot_com_margin_m"]), set(&["min", "mean"]));
        assert_eq!(keys(&v["human_com_margin_m"]), set(&["min", "mean"]));
        assert_eq!(
            keys(&v["robot_pull_force_both_hands_n"]),
            set(&["max", "mean_while_human_outside"])
        );
        assert_eq!(keys(&v["robot_mirror_error_worst_hand_m"]), set(&["max", "rms"]));
        assert!(v["plots"].is_array() && v["notes"].is_array());
    }
}

#[test]
fn summary_values_nan_as_null_and_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("summary.json");
    let s = sample_summary();
    write_summary(&path, &s).unwrap();
    let v: serde_json::Value = serde_json::from_str(&fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v["method"], "single");
    assert_eq!(v["scenario"], "balance_assistance");
    assert_eq!(v["ticks"], 2400);
    assert_eq!(v["step_time_us"]["max"], 5000.0);
    assert_eq!(v["step_time_us"]["median"], 950.0);
    assert_eq!(
        v["robot_pull_force_both_hands_n"]["mean_while_human_outside"],
        25.0
    );
    assert_eq!(v["human_com_margin_m"]["min"], -0.03);
    assert!(v["pole_lateral_travel_m"].is_null());
    assert!(v["comparison"]["metrics"]["nan_metric"].is_null());
    assert_eq!(v["comparison"]["metrics"]["human_com_margin_min_m"], -0.08);

    let back = read_summary(&path).unwrap();
    assert!(back.pole_lateral_travel_m.is_nan());
    assert_eq!(back.method, Method::Single);
    assert_eq!(back.cascaded, s.cascaded);
    assert_eq!(back.plots, s.plots);
    assert_eq!(back.ticks, s.ticks);
    assert_eq!(back.robot_pull_force_n, s.robot_pull_force_n);
    assert_eq!(v["grasp_force_max_step_n"]["robot_right_grip"], 0.4);
    assert!(v["grasp_force_max_step_n"]["robot_left_grip"].is_null());
    assert_eq!(back.grasp_force_max_step_n["robot_right_grip"], 0.4);
    assert!(back.grasp_force_max_step_n["robot_left_grip"].is_nan());

    // A summary with nothing measured: every number is null, and the file is still valid JSON.
    let mut empty = Summary::new("x", Method::Cascaded);
    empty.robot_com_backward_shift_m = f64::INFINITY;
    write_summary(&path, &empty).unwrap();
    let v: serde_json::Value = serde_json::from_str(&fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(v["method"], "cascaded");
    assert!(v["robot_com_backward_shift_m"].is_null());
    assert!(v["human_tracking_error_m"]["com_rms"].is_null());
    assert!(v["cascaded"].is_null() && v["comparison"].is_null());
}

/// PNG signature, then IHDR width and height; decodes the image and returns (width, height, distinct
/// pixel colours).
fn check_png(path: &Path) -> (u32, u32, usize) {
    let bytes = fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (w, h));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let pixels = &buf[..info.buffer_size()];
    let colours: BTreeSet<[u8; 3]> = pixels.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
    let non_white = pixels.chunks_exact(3).filter(|p| *p != [255, 255, 255]).count();
    assert!(
        non_white > 1000,
        "{}: only {non_white} non-background pixels",
        path.display()
    );
    (w, h, colours.len())
}

/// Checks that the SVG is well-formed XML and returns its text content (all text nodes, concatenated
/// with newlines).
fn check_svg(path: &Path) -> String {
    let text = fs::read_to_string(path).unwrap();
    let mut reader = quick_xml::Reader::from_str(&text);
    let mut depth = 0i32;
    let mut texts = String::new();
    let mut root = None;
    loop {
        match reader.read_event().unwrap() {
            quick_xml::events::Event::Start(e) => {
                if root.is_none() {
                    root = Some(String::from_utf8(e.name().as_ref().to_vec()).unwrap());
                }
                depth += 1;
            }
            quick_xml::events::Event::End(_) => depth -= 1,
            quick_xml::events::Event::Text(t) => {
                texts.push_str(&t.xml10_content().unwrap());
                texts.push('\n');
            }
            quick_xml::events::Event::Eof => break,
            _ => {}
        }
        assert!(depth >= 0);
    }
    assert_eq!(depth, 0, "unbalanced tags in {}", path.display());
    assert_eq!(root.as_deref(), Some("svg"));
    texts
}

fn fig4() -> Figure {
    let t: Vec<f64> = (0..2000).map(|k| k as f64 * 0.005).collect();
    let err = |scale: f64, phase: f64| -> Vec<f64> {
        t.iter()
            .map(|&t| scale * (1.0 + (3.0 * t + phase).sin()) * 1e-3)
            .collect()
    };
    let mut com_single = err(0.5, 0.3);
    com_single[700] = f64::NAN; // a gap in the log
    Figure {
        title: "Fig. 4 — human tracking errors".into(),
        panels: vec![
            LinePlot::new("Hand tracking error", "time (s)", "error (m)")
                .with_series("single MRQP", t.clone(), err(1.0, 0.0))
                .with_series("cascaded QP-MRQP", t.clone(), err(1.5, 1.0)),
            LinePlot::new("CoM tracking error", "time (s)", "error (m)")
                .with_series("single MRQP", t.clone(), com_single)
                .with_series("cascaded QP-MRQP", t.clone(), err(0.7, 2.0))
                .with_shade(3.0, 4.5, "human CoM outside support")
                .with_shade(7.0, 8.0, "human CoM outside support"),
        ],
    }
}

#[test]
fn figure_is_written_as_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("plots");
    let names = write_figure(&out, "fig4_tracking", &fig4()).unwrap();
    assert_eq!(names, ["fig4_tracking.png", "fig4_tracking.svg"]);
    let (w, h, colours) = check_png(&out.join(&names[0]));
    assert_eq!((w, h), (1000, 44 + 2 * 330));
    // Background, grid, two line colours, shading, antialiased text: many colours.
    assert!(colours > 20, "{colours} colours");
    let text = check_svg(&out.join(&names[1]));
    for needle in [
        "Fig. 4 — human tracking errors",
        "Hand tracking error",
        "CoM tracking error",
        "single MRQP",
        "cascaded QP-MRQP",
        "human CoM outside support",
        "time (s)",
        "error (m)",
    ] {
        assert!(text.contains(needle), "SVG lacks {needle:?}");
    }
    assert_eq!(
        text.matches("human CoM outside support").count(),
        1,
        "one legend entry per shade label"
    );
}

#[test]
fn png_text_is_rendered_with_the_embedded_font() {
    // Same figure with and without a title: the title band must differ, i.e. glyphs were rasterised.
    let dir = tempfile::tempdir().unwrap();
    let panel = LinePlot::new("", "", "").with_series("", vec![0.0, 1.0], vec![0.0, 1.0]);
    let with = Figure {
        title: "Interaction force".into(),
        panels: vec![panel.clone()],
    };
    let without = Figure {
        title: String::new(),
        panels: vec![panel],
    };
    write_figure(dir.path(), "with", &with).unwrap();
    write_figure(dir.path(), "without", &without).unwrap();
    let band = |name: &str| {
        let decoder = png::Decoder::new(std::io::BufReader::new(
            fs::File::open(dir.path().join(name)).unwrap(),
        ));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        reader.next_frame(&mut buf).unwrap();
        buf[..1000 * 44 * 3].to_vec()
    };
    let (a, b) = (band("with.png"), band("without.png"));
    assert!(b.iter().all(|&c| c == 255), "no title, blank band");
    let inked = a.chunks_exact(3).filter(|p| p[0] < 128).count();
    assert!(inked > 50, "title glyphs: {inked} dark pixels");
}

#[test]
fn top_view_is_written_as_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let square = |cx: f64, w: f64| vec![[cx - w, -0.1], [cx + w, -0.1], [cx + w, 0.1], [cx - w, 0.1]];
    let path: Vec<[f64; 2]> = (0..200)
        .map(|k| {
            let t = k as f64 / 200.0;
            [0.05 * t, 0.03 * (6.0 * t).sin()]
        })
        .collect();
    let view = TopView {
        title: "Support polygons and CoM ground projections".into(),
        panels: vec![
            TopPanel {
                title: "robot".into(),
                polygons: vec![GroundPolygon {
                    label: "robot support polygon".into(),
                    points: square(0.0, 0.12),
                }],
                paths: vec![GroundPath {
                    label: "robot CoM".into(),
                    points: path.clone(),
                }],
            },
            TopPanel {
                title: "human".into(),
                polygons: vec![GroundPolygon {
                    label: "human support polygon".into(),
                    points: square(1.5, 0.15),
                }],
                paths: vec![GroundPath {
                    label: "human CoM".into(),
                    points: path.iter().map(|p| [1.5 + 4.0 * p[0], p[1]]).collect(),
                }],
            },
        ],
    };
    let names = write_top_view(dir.path(), "top_view", &view).unwrap();
    assert_eq!(names, ["top_view.png", "top_view.svg"]);
    let (w, h, _) = check_png(&dir.path().join(&names[0]));
    assert_eq!((w, h), (2 * 540, 44 + 540));
    let text = check_svg(&dir.path().join(&names[1]));
    for needle in [
        "Support polygons and CoM ground projections",
        "robot",
        "human",
        "robot support polygon",
        "human CoM",
        "x (m)",
        "y (m)",
    ] {
        assert!(text.contains(needle), "SVG lacks {needle:?}");
    }
}

#[test]
fn plots_refuse_bad_input_with_typed_errors() {
    let dir = tempfile::tempdir().unwrap();
    let empty = Figure {
        title: "t".into(),
        panels: vec![],
    };
    assert!(matches!(
        write_figure(dir.path(), "a", &empty),
        Err(ReportError::InvalidInput { .. })
    ));
    let ragged = Figure {
        title: "t".into(),
        panels: vec![LinePlot::new("p", "x", "y").with_series("s", vec![0.0, 1.0], vec![0.0])],
    };
    assert!(matches!(
        write_figure(dir.path(), "a", &ragged),
        Err(ReportError::InvalidInput { .. })
    ));
    let ok = Figure {
        title: "t".into(),
        panels: vec![LinePlot::new("p", "x", "y")],
    };
    for stem in ["", "a/b", "..", "c\\d"] {
        assert!(
            matches!(
                write_figure(dir.path(), stem, &ok),
                Err(ReportError::InvalidInput { .. })
            ),
            "{stem:?}"
        );
    }
    assert!(matches!(
        write_top_view(dir.path(), "v", &TopView::default()),
        Err(ReportError::InvalidInput { .. })
    ));
    // Degenerate but valid data: empty panel, constant and all-NaN series, a single point.
    let odd = Figure {
        title: "odd".into(),
        panels: vec![
            LinePlot::new("empty", "x", "y"),
            LinePlot::new("flat", "x", "y")
                .with_series("constant", vec![0.0, 1.0, 2.0], vec![5.0; 3])
                .with_series("nan", vec![0.0, 1.0], vec![f64::NAN; 2])
                .with_series("point", vec![1.0], vec![5.0])
                .with_shade(f64::NAN, 1.0, "bad shade"),
            LinePlot::new("extreme", "x", "y")
                .with_series("huge", vec![-1e308, 0.0, 1e308], vec![f64::MAX, 0.0, -f64::MAX])
                .with_series("tiny", vec![0.0, 5e-324], vec![5e-324, 0.0]),
        ],
    };
    write_figure(dir.path(), "odd", &odd).unwrap();
    let odd_view = TopView {
        title: "odd".into(),
        panels: vec![
            TopPanel::default(),
            TopPanel {
                title: "extreme".into(),
                polygons: vec![GroundPolygon {
                    label: "huge".into(),
                    points: vec![[-f64::MAX, 0.0], [f64::MAX, 0.0], [0.0, f64::MAX]],
                }],
                paths: vec![GroundPath {
                    label: "one point".into(),
                    points: vec![[0.0, 0.0], [f64::NAN, 1.0]],
                }],
            },
        ],
    };
    write_top_view(dir.path(), "odd_view", &odd_view).unwrap();
}

#[test]
fn progress_counts_ticks_and_is_hidden_off_terminal() {
    let p = Progress::hidden(100);
    p.inc(30);
    p.set_message("QP failures: 0");
    p.inc(70);
    assert_eq!(p.position(), 100);
    assert!(!p.is_visible());
    p.finish();
    // Under `cargo test` stderr is captured or redirected in CI; either way nothing must break.
    let q = Progress::new(10, "scenario");
    q.inc(10);
    q.finish();
}

#[test]
fn max_step_is_the_largest_change_between_consecutive_samples_inside() {
    let x = [
        [0.0, 0.0, 0.0],
        [3.0, 4.0, 0.0],
        [3.0, 4.0, 1.0],
        [100.0, 0.0, 0.0],
        [100.0, 0.0, 2.0],
    ];
    assert_eq!(max_step(&x, &[true; 5]), (97.0f64 * 97.0 + 16.0 + 1.0).sqrt());
    // Pairs with an end outside are skipped: only (1, 2) remains, then (0, 1) and (1, 2).
    assert_eq!(max_step(&x, &[false, true, true, false, true]), 1.0);
    assert_eq!(max_step(&x, &[true, true, true, false, true]), 5.0);
    assert!(max_step(&x, &[true, false, true, false, true]).is_nan());
    assert!(max_step(&[], &[]).is_nan());
    let nan = [[0.0; 3], [f64::NAN, 0.0, 0.0], [0.0, 0.0, 0.5]];
    assert!(max_step(&nan, &[true; 3]).is_nan());
}

/// The summary's grasp-force steps from a run log: only consecutive grasp ticks, every grasp the log has.
#[test]
fn grasp_force_steps_are_read_from_the_log_during_the_grasp() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    let header = [
        "time_s",
        "grasp",
        "status",
        "a_grip_fx_n",
        "a_grip_fy_n",
        "a_grip_fz_n",
        "b_grip_fx_n",
        "b_grip_fy_n",
        "b_grip_fz_n",
    ];
    let mut log = CsvLog::create(&path, &header).unwrap();
    // Tick 0 -> 1 makes the grasp (a 10 N jump, not counted); then steps of (0.1, 0.2, 0.2) and 3 N.
    let rows: [(u64, [f64; 3], [f64; 3]); 4] = [
        (0, [0.0; 3], [0.0; 3]),
        (1, [10.0, 0.0, 0.0], [1.0, 2.0, 3.0]),
        (1, [10.1, 0.2, 0.2], [1.0, 2.0, 3.0]),
        (1, [10.1, 0.2, 3.2], [1.0, 2.0, 3.5]),
    ];
    for (k, (g, a, b)) in rows.iter().enumerate() {
        log.push_f64(k as f64 * 0.005)
            .push_u64(*g)
            .push_str("Solved, \"ok\"")
            .push_f64s(a)
            .push_f64s(b);
        log.end_row().unwrap();
    }
    log.finish().unwrap();
    let steps = grasp_force_max_steps(&path, &["a_grip", "b_grip", "c_grip"]).unwrap();
    assert_eq!(steps.len(), 2, "{steps:?}");
    assert!((steps["a_grip"] - 3.0).abs() < 1e-12, "{steps:?}");
    assert!((steps["b_grip"] - 0.5).abs() < 1e-12, "{steps:?}");
    // The columns are read back bit for bit.
    let cols = read_columns(&path, &["a_grip_fz_n", "nothing"]).unwrap();
    assert_eq!(cols[0].as_deref(), Some(&[0.0, 0.0, 0.2, 3.2][..]));
    assert!(cols[1].is_none());
    assert!(grasp_force_max_steps(dir.path().join("missing.csv"), &["a_grip"]).is_err());
}

/// The files of `dir`, sorted (temporary files included: they start with a dot).
fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn a_log_dropped_before_finish_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    let mut log = CsvLog::create(&path, &["t_s", "x_m"]).unwrap();
    for k in 0..1000 {
        log.push_f64(k as f64).push_f64(0.5).end_row().unwrap();
    }
    log.flush().unwrap();
    assert_eq!(files_in(dir.path()).len(), 1, "the rows are in a temporary file");
    assert!(
        !path.exists(),
        "nothing under the final name while the run goes on"
    );
    drop(log); // the run failed before the end
    assert!(files_in(dir.path()).is_empty(), "{:?}", files_in(dir.path()));
}

#[test]
fn a_failing_write_leaves_no_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    // Each final name is taken by a folder with a file in it: the last step, the rename, fails.
    for name in ["log.csv", "summary.json", "fig.png", "raw.bin"] {
        fs::create_dir(dir.path().join(name)).unwrap();
        fs::write(dir.path().join(name).join("keep"), "x").unwrap();
    }
    let before = files_in(dir.path());

    let mut log = CsvLog::create(dir.path().join("log.csv"), &["a"]).unwrap();
    log.push_f64(1.0).end_row().unwrap();
    let e = log.finish().unwrap_err();
    assert!(
        matches!(e, ReportError::Io { .. }) && e.to_string().contains("log.csv"),
        "{e}"
    );

    let e = write_summary(dir.path().join("summary.json"), &sample_summary()).unwrap_err();
    assert!(e.to_string().contains("summary.json"), "{e}");

    let e = write_figure(dir.path(), "fig", &fig4()).unwrap_err();
    assert!(e.to_string().contains("fig.png"), "{e}");

    let e = write_atomic(dir.path().join("raw.bin"), b"bytes").unwrap_err();
    assert!(e.to_string().contains("raw.bin"), "{e}");

    // No temporary file is left; the figure's other file, its SVG, is complete (well-formed) or absent.
    let after: Vec<String> = files_in(dir.path())
        .into_iter()
        .filter(|n| n != "fig.svg")
        .collect();
    assert_eq!(after, before);
    if dir.path().join("fig.svg").exists() {
        check_svg(&dir.path().join("fig.svg"));
    }
}

#[test]
fn a_staged_file_replaces_the_old_one_only_when_complete() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.txt");
    write_atomic(&path, b"old\n").unwrap();
    let staged = StagedFile::new(&path).unwrap();
    staged.create().unwrap().write_all(b"new, half").unwrap();
    assert_eq!(
        fs::read_to_string(&path).unwrap(),
        "old\n",
        "the old file is intact while writing"
    );
    drop(staged);
    assert_eq!(
        fs::read_to_string(&path).unwrap(),
        "old\n",
        "an abandoned write changes nothing"
    );
    assert_eq!(files_in(dir.path()), ["out.txt"]);
    let staged = StagedFile::new(&path).unwrap();
    staged.create().unwrap().write_all(b"new\n").unwrap();
    assert_eq!(staged.commit().unwrap(), path);
    assert_eq!(fs::read_to_string(&path).unwrap(), "new\n");
    assert_eq!(files_in(dir.path()), ["out.txt"]);
}

/// An error with a message and an optional cause, for chains.
#[derive(Debug)]
struct Layer(String, Option<Box<Layer>>);

impl std::fmt::Display for Layer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Layer {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.1.as_deref().map(|e| e as _)
    }
}

#[test]
fn an_error_chain_says_each_cause_once() {
    let dir = tempfile::tempdir().unwrap();
    let e = CsvLog::create(dir.path().join("none").join("log.csv"), &["a"]).unwrap_err();
    let line = error_chain(&e);
    assert_eq!(line.matches("No such file or directory").count(), 1, "{line}");
    assert!(line.contains("log.csv") && line.contains("hint"), "{line}");

    let layers = |texts: &[&str]| {
        texts
            .iter()
            .rev()
            .fold(None, |inner, t| Some(Box::new(Layer(t.to_string(), inner))))
            .unwrap()
    };
    // Distinct causes are all kept, in order; a repeated one is said once.
    assert_eq!(
        error_chain(&*layers(&[
            "running the scenario",
            "reading take.mvnx",
            "line 3: bad tag"
        ])),
        "running the scenario: reading take.mvnx: line 3: bad tag"
    );
    assert_eq!(
        error_chain(&*layers(&[
            "cannot read f: gone (os error 2)",
            "gone (os error 2)",
            "gone"
        ])),
        "cannot read f: gone (os error 2)"
    );
    assert_eq!(error_chain(&*layers(&["outer", "", "root"])), "outer: root");
}

#[test]
fn a_range_states_its_interval_in_the_message() {
    let rate = Range::above(0.0, 10_000.0, "Hz");
    assert_eq!(rate.to_string(), "(0, 10000] Hz");
    assert_eq!(rate.parse("200"), Ok(200.0));
    assert_eq!(rate.parse("10000"), Ok(10_000.0));
    assert_eq!(rate.parse("1e9"), Err("must be in (0, 10000] Hz".to_string()));
    for bad in ["0", "-1", "nan", "inf", "10000.5"] {
        assert!(rate.parse(bad).is_err(), "{bad}");
    }
    assert!(rate.parse("fast").unwrap_err().contains("not a number"));
    assert_eq!(
        rate.check("--rate", 1e9),
        Err("--rate must be in (0, 10000] Hz, got 1e9".to_string())
    );
    assert_eq!(
        Range::closed(1.0, 2.3, "m").check("--height", -1.0),
        Err("--height must be in [1, 2.3] m, got -1".to_string())
    );
    assert_eq!(Range::closed(0.0, 10.0, "").to_string(), "[0, 10]");
}

#[test]
fn log_columns_are_named_after_the_joints() {
    use mrqp_dynamics::{InertialSpec, Model, ModelSpec, RootJoint};
    let urdf = mrqp_test_support::model_urdf_path("jvrc1").unwrap_or_else(|e| panic!("{e}"));
    let jvrc1 = Model::compile(&mrqp_urdf::load_file(&urdf, RootJoint::FreeFlyer).unwrap().spec).unwrap();
    let human =
        mrqp_human::build_human(&mrqp_human::HumanParams::new(1.75, 70.0, mrqp_human::Sex::Male)).unwrap();
    let human = Model::compile(&human.spec).unwrap();
    let pole = Model::compile(&ModelSpec::rigid_body(
        "pole",
        "pole",
        InertialSpec::solid_cylinder_y(5.0, 0.015, 1.0),
    ))
    .unwrap();
    for (entity, model) in [("jvrc1", &jvrc1), ("human", &human), ("pole", &pole)] {
        let c = state_columns(entity, model);
        assert_eq!(c.len(), model.nq + model.nv, "{entity}");
        let unique: BTreeSet<&String> = c.iter().collect();
        assert_eq!(unique.len(), c.len(), "{entity}: names repeat");
        assert!(c.iter().all(|n| n.starts_with(&format!("{entity}_"))), "{entity}");
        assert_eq!(
            c[..7],
            ["x", "y", "z", "qx", "qy", "qz", "qw"].map(|a| format!("{entity}_q_base_{a}")),
            "{entity}"
        );
        assert_eq!(
            c[model.nq..model.nq + 6],
            ["vx", "vy", "vz", "wx", "wy", "wz"].map(|a| format!("{entity}_v_base_{a}")),
            "{entity}"
        );
    }
    // Every actuated joint of JVRC-1 by its name, at its place in q and v.
    let c = state_columns("jvrc1", &jvrc1);
    for j in 2..jvrc1.njoints {
        let name = &jvrc1.names[j];
        assert_eq!(c[jvrc1.idx_q[j]], format!("jvrc1_q_{name}"));
        assert_eq!(c[jvrc1.nq + jvrc1.idx_v[j]], format!("jvrc1_v_{name}"));
    }
    assert!(c.contains(&"jvrc1_q_L_HIP_P".to_string()));
    let h = state_columns("human", &human);
    assert!(h.iter().any(|n| n.starts_with("human_q_jL5S1")), "{:?}", &h[..12]);
}

#[test]
fn hand_keys_say_which_hand_and_old_summaries_still_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("summary.json");
    let s = sample_summary();
    write_summary(&path, &s).unwrap();
    let text = fs::read_to_string(&path).unwrap();
    for old in [
        "\"robot_pull_force_n\"",
        "\"hands_max\"",
        "\"robot_mirror_error_m\"",
    ] {
        assert!(!text.contains(old), "{old} is written under its new name");
    }
    // A summary written before the keys said which hand reads back with the same numbers.
    let old = text
        .replace("robot_pull_force_both_hands_n", "robot_pull_force_n")
        .replace("worst_hand_max", "hands_max")
        .replace("worst_hand_rms", "hands_rms")
        .replace("robot_mirror_error_worst_hand_m", "robot_mirror_error_m");
    fs::write(&path, old).unwrap();
    let back = read_summary(&path).unwrap();
    assert_eq!(back.robot_pull_force_n, s.robot_pull_force_n);
    assert_eq!(back.human_tracking_error_m, s.human_tracking_error_m);
    assert_eq!(back.robot_mirror_error_m, s.robot_mirror_error_m);
}
