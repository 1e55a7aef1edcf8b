//! Errors name the file, line, column and key that set the bad value, in one line.

use super::super::{ConfigError, Section};
use super::{message, resolve_with, user, with_value};

fn bad_value(section: Section, key: &str, value: &str) -> (String, usize) {
    let (text, line) = with_value(section, key, value);
    let name = format!("user/{section}.toml");
    (
        message(resolve_with(vec![(section, user(&name, &text))], None)),
        line,
    )
}

#[test]
fn a_bad_value_names_file_line_column_and_field() {
    let (error, line) = bad_value(Section::Nmpc, "q_x", "-3");
    assert_eq!(
        error,
        format!("user/nmpc.toml:{line}:1: q_x must be >= 0, got -3")
    );
}

#[test]
fn nan_and_infinity_are_rejected() {
    let (error, line) = bad_value(Section::Nmpc, "dt", "nan");
    assert_eq!(
        error,
        format!("user/nmpc.toml:{line}:1: dt must be finite, got NaN")
    );
    let (error, line) = bad_value(Section::Nmpc, "q_yaw", "inf");
    assert_eq!(
        error,
        format!("user/nmpc.toml:{line}:1: q_yaw must be finite, got inf")
    );
}

#[test]
fn a_value_in_a_sub_table_is_named_by_its_dotted_path() {
    let (error, line) = bad_value(Section::Planner, "prob_hit", "1.5");
    assert_eq!(
        error,
        format!("user/planner.toml:{line}:1: grid.prob_hit must be in (0, 1), got 1.5")
    );
}

#[test]
fn a_wrong_type_is_reported_at_its_key() {
    let (error, line) = bad_value(Section::Nmpc, "horizon", "\"long\"");
    assert!(
        error.starts_with(&format!(
            "user/nmpc.toml:{line}:1: horizon has the wrong type: "
        )),
        "{error}"
    );
}

#[test]
fn an_unknown_key_in_a_sub_table_is_reported_at_that_key() {
    let text = "[robot_ekf]\ninitial_covariance = 1e-9\n  bogus = 1\n";
    let error = message(resolve_with(
        vec![(Section::Estimation, user("e.toml", text))],
        None,
    ));
    assert!(
        error.starts_with("e.toml:3:3: robot_ekf.bogus is an unknown field, expected one of"),
        "{error}"
    );
}

#[test]
fn a_missing_key_is_reported_at_its_table() {
    let text = "horizon = 20\n";
    let error = message(resolve_with(
        vec![(Section::Nmpc, user("n.toml", text))],
        None,
    ));
    assert!(error.starts_with("n.toml:1:1: "), "{error}");
    assert!(error.ends_with(" is missing"), "{error}");
}

#[test]
fn a_bad_array_element_is_reported_at_its_array() {
    let (text, _) = with_value(Section::Estimation, "fuse", "[\"vx\", \"vz\"]");
    let error = message(resolve_with(
        vec![(Section::Estimation, user("e.toml", &text))],
        None,
    ));
    assert!(
        error.contains(": robot_ekf.wheel_odom.fuse[1] has an unknown value `vz`"),
        "{error}"
    );
}

#[test]
fn a_field_an_input_cannot_measure_is_rejected() {
    let (text, line) = with_value(Section::Estimation, "fuse", "[\"vx\", \"yaw\"]");
    let error = message(resolve_with(
        vec![(Section::Estimation, user("e.toml", &text))],
        None,
    ));
    assert!(
        error.starts_with(&format!(
            "e.toml:{line}:1: robot_ekf.wheel_odom.fuse may only hold"
        )),
        "{error}"
    );
}

#[test]
fn a_syntax_error_points_into_the_file() {
    let error = message(resolve_with(
        vec![(
            Section::Rt,
            user("rt.toml", "loop_rate_hz = 100.0\nmiss_hold_count = = 3\n"),
        )],
        None,
    ));
    assert!(error.starts_with("rt.toml:2:"), "{error}");
}

#[test]
fn an_overlay_value_is_reported_in_the_overlay() {
    let overlay = "name = \"a\"\n\n[nmpc]\nq_obs = -1.0\n";
    let error = message(resolve_with(vec![], Some(user("mine.toml", overlay))));
    assert_eq!(error, "mine.toml:4:1: nmpc.q_obs must be >= 0, got -1");
}

#[test]
fn an_overlay_replacing_a_table_with_a_value_is_reported_in_the_overlay() {
    let overlay = "name = \"a\"\n[estimation]\nrobot_ekf = 3\n";
    let error = message(resolve_with(vec![], Some(user("mine.toml", overlay))));
    assert!(
        error.starts_with("mine.toml:3:1: estimation.robot_ekf has the wrong type"),
        "{error}"
    );
}

#[test]
fn a_cross_field_rule_points_at_the_key_the_user_set() {
    // miss_hold_count <= miss_safe_stop_count, broken from either side.
    let overlay = "name = \"hh\"\n[rt]\nmiss_safe_stop_count = 2\n";
    let error = message(resolve_with(vec![], Some(user("o.toml", overlay))));
    assert_eq!(
        error,
        "o.toml:3:1: rt.miss_safe_stop_count must be >= miss_hold_count (3), got 2"
    );
    let overlay = "name = \"hh\"\n[rt]\nmiss_hold_count = 11\n";
    let error = message(resolve_with(vec![], Some(user("o.toml", overlay))));
    assert_eq!(
        error,
        "o.toml:3:1: rt.miss_hold_count must be <= miss_safe_stop_count (10), got 11"
    );
}

#[test]
fn a_rule_across_sections_points_at_the_user_file() {
    let (text, line) = with_value(Section::Sensors, "depth_max", "3.0");
    let error = message(resolve_with(
        vec![(Section::Sensors, user("s.toml", &text))],
        None,
    ));
    assert_eq!(
        error,
        format!("s.toml:{line}:1: camera.depth_max must be >= planner.grid.range_max (4), got 3")
    );
    let (text, line) = with_value(Section::Rt, "loop_rate_hz", "1000.0");
    let error = message(resolve_with(
        vec![(Section::Rt, user("r.toml", &text))],
        None,
    ));
    assert!(
        error.starts_with(&format!(
            "r.toml:{line}:1: loop_rate_hz must be < 1 / nmpc.solve_deadline"
        )),
        "{error}"
    );
    // 50 Hz passes the deadline rule but no longer matches the NMPC's warm-start shift.
    let (text, line) = with_value(Section::Rt, "loop_rate_hz", "50.0");
    let error = message(resolve_with(
        vec![(Section::Rt, user("r.toml", &text))],
        None,
    ));
    assert_eq!(
        error,
        format!("r.toml:{line}:1: loop_rate_hz must be 1 / nmpc.solve_period (100 Hz), got 50")
    );
}

#[test]
fn overlay_top_level_keys_are_checked() {
    let cases = [
        (
            "name = \"zz\"\n",
            "o.toml:1:1: name must be one of a, a_nc, hh, hh_nc, oc, oc_nc, y0, y0_nc, got \"zz\"",
        ),
        (
            "name = 3\n",
            "o.toml:1:1: name must be a string, got integer",
        ),
        (
            "description = \"x\"\n",
            "o.toml:1:1: name is missing: a scenario file must say which scenario it is \
             (a, a_nc, hh, hh_nc, oc, oc_nc, y0, y0_nc)",
        ),
        (
            "name = \"a\"\n[world]\nx = 1\n",
            "o.toml:2:2: world is not a section, expected name, description or one of \
             robot, sensors, estimation, nmpc, planner, rt",
        ),
        (
            "name = \"a\"\nnmpc = 1\n",
            "o.toml:2:1: nmpc must be a table of nmpc keys, got integer",
        ),
        (
            "name = \"a\"\n[nmpc]\nq_zz = 1\n",
            "o.toml:3:1: nmpc.q_zz is an unknown field, expected one of",
        ),
    ];
    for (overlay, expected) in cases {
        let error = message(resolve_with(vec![], Some(user("o.toml", overlay))));
        assert!(error.starts_with(expected), "{error}\nexpected {expected}");
    }
}

#[test]
fn a_file_named_after_a_scenario_must_be_that_scenario() {
    let dir = std::env::temp_dir().join(format!("swivel-config-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("a_nc.toml");
    std::fs::write(&path, "name = \"a\"\n").unwrap();
    let sources = super::super::ConfigSources::default()
        .with_scenario(super::super::ScenarioSource::File(path.clone()));
    let error = super::super::Config::load(&sources)
        .unwrap_err()
        .to_string();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(
        error,
        format!(
            "{}:1:1: name must be \"a_nc\" to match the file, got \"a\"",
            path.display()
        )
    );
}

#[test]
fn a_missing_file_names_the_path() {
    let sources = super::super::ConfigSources::default()
        .with_section_file(Section::Robot, "/nonexistent/robot.toml");
    let error = super::super::Config::load(&sources).unwrap_err();
    assert!(matches!(error, ConfigError::Read { .. }));
    assert!(
        error
            .to_string()
            .starts_with("/nonexistent/robot.toml: cannot read: "),
        "{error}"
    );
}

#[test]
fn the_safety_layer_parameters_are_range_checked() {
    let overlay = "name = \"hh\"\n[rt.safety]\ndeceleration = 0.0\n";
    let error = message(resolve_with(vec![], Some(user("o.toml", overlay))));
    assert!(
        error.starts_with("o.toml:3:1: rt.safety.deceleration must be in [0.1, 50]"),
        "{error}"
    );
    let overlay = "name = \"hh\"\n[rt.safety]\nmargin = -0.01\n";
    let error = message(resolve_with(vec![], Some(user("o.toml", overlay))));
    assert!(error.contains("safety.margin"), "{error}");
}

/// Issue 18: every numeric key has a range a robot can use. An absurd value (a horizon that
/// allocates 32 GB, one that hangs the solver, rates of a GHz, distances of 1e300 m, buffer counts
/// in the billions) is refused at its key with the range it broke, in one line.
#[test]
fn absurd_values_are_refused_at_their_key_with_the_range() {
    let cases: &[(&str, &str, &str, &str)] = &[
        // (table, key, value, message after "<table>.<key> ")
        (
            "nmpc",
            "horizon",
            "1000000000",
            "must be <= 200, got 1000000000",
        ),
        ("nmpc", "horizon", "5000", "must be <= 200, got 5000"),
        ("nmpc", "horizon", "0", "must be >= 1, got 0"),
        ("nmpc", "dt", "1e300", "must be <= 1, got 1e300"),
        ("nmpc", "dt", "1e-9", "must be >= 0.001, got 1e-9"),
        ("nmpc", "q_x", "1e300", "must be <= 1000000, got 1e300"),
        ("nmpc", "v_x_max", "1000.0", "must be <= 10, got 1000"),
        ("nmpc", "v_yaw_cam_max", "1e6", "must be <= 20, got 1000000"),
        ("nmpc", "min_dist", "1e300", "must be <= 10, got 1e300"),
        (
            "nmpc",
            "max_sqp_iterations",
            "4000000000",
            "must be <= 100, got 4000000000",
        ),
        (
            "nmpc",
            "qp_max_iterations",
            "1000000",
            "must be <= 1000, got 1000000",
        ),
        ("nmpc", "solve_period", "3600.0", "must be <= 1, got 3600"),
        (
            "nmpc",
            "oscillation_timeout",
            "1e9",
            "must be <= 3600, got 1000000000",
        ),
        (
            "nmpc",
            "heading_blend_far",
            "1e300",
            "must be <= 100, got 1e300",
        ),
        (
            "nmpc",
            "max_consecutive_failures",
            "4000000000",
            "must be <= 360000, got 4000000000",
        ),
        (
            "planner",
            "decision_rate_hz",
            "1e9",
            "must be <= 10000, got 1000000000",
        ),
        ("planner", "obstacle_rate_hz", "-5.0", "must be > 0, got -5"),
        (
            "planner.slam",
            "short_term_memory",
            "1000000000000000000",
            "must be <= 100000, got 1000000000000000000",
        ),
        (
            "planner.slam",
            "proximity_max_graph_depth",
            "1000000000000000",
            "must be <= 100000, got 1000000000000000",
        ),
        (
            "planner.slam",
            "loop_candidates",
            "1000000000",
            "must be in [1, 100], got 1000000000",
        ),
        (
            "planner.grid",
            "cell_size",
            "1e-6",
            "must be >= 0.01, got 1e-6",
        ),
        (
            "planner.grid",
            "map_size",
            "1e300",
            "must be in [0.5, 200], got 1e300",
        ),
        (
            "planner.exploration",
            "max_paths",
            "1000000000000",
            "must be in [1, 100], got 1000000000000",
        ),
        (
            "planner.exploration",
            "waypoint_spacing",
            "1e-9",
            "must be >= 0.01, got 1e-9",
        ),
        (
            "planner.exploration",
            "frontier_size_threshold",
            "4000000000",
            "must be <= 64000000, got 4000000000",
        ),
        (
            "planner.recovery",
            "max_replans",
            "4000000000",
            "must be <= 1000, got 4000000000",
        ),
        (
            "planner.recovery",
            "emergency_spin_duration",
            "1e300",
            "must be <= 3600, got 1e300",
        ),
        ("robot", "wheel_radius", "1e300", "must be <= 1, got 1e300"),
        (
            "robot",
            "motor_watchdog",
            "3600.0",
            "must be <= 10, got 3600",
        ),
        (
            "robot.wheel_pid",
            "kp",
            "1e300",
            "must be <= 1000000, got 1e300",
        ),
        (
            "robot.camera_joint",
            "pid_period",
            "100.0",
            "must be <= 1, got 100",
        ),
        (
            "rt",
            "loop_rate_hz",
            "1e9",
            "must be <= 10000, got 1000000000",
        ),
        ("rt", "loop_rate_hz", "-1.0", "must be > 0, got -1"),
        (
            "rt",
            "miss_safe_stop_count",
            "4000000000",
            "must be <= 10000, got 4000000000",
        ),
        ("rt.stale", "imu", "1e300", "must be <= 10, got 1e300"),
        (
            "sensors.imu",
            "rate_hz",
            "1e9",
            "must be <= 10000, got 1000000000",
        ),
        ("sensors.lidar", "rate_hz", "-1.0", "must be > 0, got -1"),
        (
            "sensors.lidar",
            "range_noise",
            "1e300",
            "must be <= 10, got 1e300",
        ),
        (
            "sensors.camera",
            "width_px",
            "1000000000000",
            "must be in [1, 16384], got 1000000000000",
        ),
        (
            "sensors.wheel_encoders",
            "ticks_per_rev",
            "4000000000",
            "must be <= 16777216, got 4000000000",
        ),
        (
            "sensors.texture",
            "vocabulary",
            "4000000000",
            "must be <= 1000000, got 4000000000",
        ),
        (
            "sensors.texture",
            "density",
            "1e300",
            "must be <= 1000, got 1e300",
        ),
        (
            "sensors.texture",
            "region_size",
            "1e-9",
            "must be >= 0.1, got 1e-9",
        ),
        (
            "sensors.ground_truth",
            "rate_hz",
            "1e-300",
            "must be >= 0.01, got 1e-300",
        ),
        (
            "estimation.robot_ekf",
            "initial_covariance",
            "1e300",
            "must be <= 1000000, got 1e300",
        ),
        (
            "estimation.robot_ekf.process_noise",
            "x",
            "1e300",
            "must be <= 1000000, got 1e300",
        ),
        (
            "estimation.robot_ekf",
            "max_measurement_lag",
            "1e300",
            "must be <= 10, got 1e300",
        ),
        (
            "estimation.camera_ekf",
            "max_measurement_lag",
            "1e9",
            "must be <= 10, got 1000000000",
        ),
    ];
    assert!(cases.len() >= 25);
    for (table, key, value, expected) in cases {
        // A scenario overlay: the key is on line 3.
        let overlay = format!("name = \"hh\"\n[{table}]\n{key} = {value}\n");
        let error = message(resolve_with(vec![], Some(user("o.toml", &overlay))));
        assert_eq!(
            error,
            format!("o.toml:3:1: {table}.{key} {expected}"),
            "{table}.{key} = {value}"
        );
    }
}
