//! The printed report: a run without a cascaded comparison (a live run, the cascaded method itself) prints
//! no "cascaded" figure (it printed "cascaded NaN m"); a run with one prints it.

use mrqp_scenario::report::{Method, Summary, Tracking};

fn tracking(hands_max: f64) -> Tracking {
    Tracking {
        hands_max,
        hands_rms: hands_max / 2.0,
        com_max: 0.001,
        com_rms: 0.0005,
    }
}

#[test]
fn the_cascaded_figure_is_printed_only_when_the_run_has_one() {
    let mut s = Summary::new("balance-assist", Method::Single);
    s.human_tracking_error_m = tracking(0.00025);
    s.pole_lateral_travel_m = 0.1;
    s.robot_mirror_error_m.max = 0.002;
    let live = mrqp_cli::tracking_line(&s);
    assert!(!live.contains("cascaded") && !live.contains("NaN"), "{live}");
    assert!(
        live.contains("asked method 0.0003 m; pole travel 0.100 m"),
        "{live}"
    );

    // Control: the file run's comparison is printed.
    s.cascaded = Some(tracking(0.0123));
    let file = mrqp_cli::tracking_line(&s);
    assert!(
        file.contains("asked method 0.0003 m, cascaded 0.0123 m;"),
        "{file}"
    );
}
