//! Route files: a good file becomes the expected plan; every bad one is a one-line error that
//! points at the right line.

use planner::route::Route;
use publishers::Message;
use std::f64::consts::PI;

const GOOD: &str = r#"# a comment
name = "tour"
world = "apartment"

[[waypoint]]
x = 3.0
y = 3.6
heading_deg = 90.0
reach_heading = true

[[waypoint]]   # no heading: along the leg in
x = 4.0
y = 4.6

[[waypoint]]
x = -1.5
y = 2.0
heading_deg = 270.0   # wraps to -90
"#;

#[test]
fn a_good_file_becomes_the_expected_plan() {
    let route = Route::parse("good.toml", GOOD).unwrap();
    assert_eq!(route.name, "tour");
    assert_eq!(route.world.as_deref(), Some("apartment"));
    let plan = route.to_plan(7);
    plan.validate().unwrap();
    assert_eq!(plan.plan_id, 7);
    assert_eq!(plan.count, 3);
    assert_eq!(plan.header.stamp_ns, 0);
    let w = plan.waypoints();
    assert_eq!(w[0].position, [3.0, 3.6]);
    assert_eq!(w[0].heading, PI / 2.0);
    assert_eq!(w[0].must_reach_heading, 1);
    assert_eq!(w[1].position, [4.0, 4.6]);
    assert!((w[1].heading - PI / 4.0).abs() < 1e-12, "{}", w[1].heading);
    assert_eq!(w[1].must_reach_heading, 0);
    assert_eq!(w[2].position, [-1.5, 2.0]);
    assert!((w[2].heading + PI / 2.0).abs() < 1e-12, "{}", w[2].heading);
    assert!(
        plan.waypoints[3..]
            .iter()
            .all(|w| *w == bytemuck::Zeroable::zeroed())
    );
    // Waypoint locations point at their tables.
    assert_eq!(route.waypoints[1].at.line, 11);
    // A plan from waypoint 1 on.
    let rest = route.to_plan_from(8, 1);
    assert_eq!(rest.count, 2);
    assert_eq!(rest.waypoints[0], w[1]);
    assert_eq!(rest.waypoints[1], w[2]);
}

#[test]
fn headings_wrap_into_minus_pi_to_pi() {
    // Integers are accepted where floats are expected.
    let text = "name = \"w\"\n[[waypoint]]\nx = 0\ny = 0\nheading_deg = -180\n[[waypoint]]\nx = 1.0\ny = 0.0\nheading_deg = 360.0\n";
    let route = Route::parse("w.toml", text).unwrap();
    assert_eq!(route.waypoints[0].position, [0.0, 0.0]);
    assert_eq!(route.waypoints[0].heading, PI);
    assert_eq!(route.waypoints[1].heading, 0.0);
}

fn error(text: &str) -> String {
    let e = Route::parse("r.toml", text).unwrap_err().to_string();
    assert!(!e.contains('\n'), "not one line: {e:?}");
    e
}

#[test]
fn an_unknown_key_is_named_with_its_line() {
    let e = error("name = \"r\"\n[[waypoint]]\nx = 1.0\ny = 1.0\nheadin_deg = 3.0\n");
    assert!(e.starts_with("r.toml:5:1: "), "{e}");
    assert!(e.contains("headin_deg"), "{e}");
}

#[test]
fn an_unknown_top_level_key_is_named_with_its_line() {
    let e = error("name = \"r\"\nspeed = 2.0\n[[waypoint]]\nx = 1.0\ny = 1.0\n");
    assert!(e.starts_with("r.toml:2:1: "), "{e}");
    assert!(e.contains("speed"), "{e}");
}

#[test]
fn a_missing_y_is_named_with_its_waypoint() {
    let e = error("name = \"r\"\n[[waypoint]]\nx = 1.0\ny = 1.0\n[[waypoint]]\nx = 2.0\n");
    assert!(e.starts_with("r.toml:5:"), "{e}");
    assert_eq!(e, "r.toml:5:1: waypoint[1]: missing field `y`");
}

#[test]
fn a_non_finite_x_is_rejected_at_its_value() {
    let e = error("name = \"r\"\n[[waypoint]]\nx = 1.0\ny = 1.0\n[[waypoint]]\nx = inf\ny = 1.0\n");
    assert_eq!(e, "r.toml:6:5: waypoint[1].x must be finite, not inf");
    let e = error("name = \"r\"\n[[waypoint]]\nx = 1.0\ny = nan\n");
    assert_eq!(e, "r.toml:4:5: waypoint[0].y must be finite, not NaN");
}

#[test]
fn a_heading_beyond_a_turn_is_rejected() {
    let e = error("name = \"r\"\n[[waypoint]]\nx = 1.0\ny = 1.0\nheading_deg = 400.0\n");
    assert_eq!(
        e,
        "r.toml:5:15: waypoint[0].heading_deg must lie in [-360, 360] degrees, not 400"
    );
}

#[test]
fn zero_waypoints_are_rejected() {
    let e = error("# nothing\nname = \"r\"\n");
    assert!(e.starts_with("r.toml:1:1: waypoint is missing"), "{e}");
}

#[test]
fn more_than_128_waypoints_are_rejected_at_the_129th() {
    let mut text = String::from("name = \"r\"\n");
    for i in 0..129 {
        text.push_str(&format!("[[waypoint]]\nx = {i}.0\ny = 1.0\n"));
    }
    let e = error(&text);
    // Waypoint k starts at line 2 + 3k.
    assert!(
        e.starts_with(&format!(
            "r.toml:{}:1: waypoint[128] is one too many",
            2 + 3 * 128
        )),
        "{e}"
    );
}

#[test]
fn a_wrong_type_is_rejected_at_its_value() {
    let e = error("name = \"r\"\n[[waypoint]]\nx = \"one\"\ny = 1.0\n");
    assert!(e.starts_with("r.toml:3:5: "), "{e}");
    assert_eq!(
        e,
        "r.toml:3:5: waypoint[0].x: invalid type: string \"one\", expected f64"
    );
}

#[test]
fn a_syntax_error_points_at_its_line() {
    let e = error("name = \"r\"\n[[waypoint]]\nx = 1.0\ny = = 1.0\n");
    assert!(e.starts_with("r.toml:4:"), "{e}");
}

#[test]
fn a_missing_file_is_one_line() {
    let e = Route::load(std::path::Path::new("/nonexistent/route.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("/nonexistent/route.toml: cannot read"), "{e}");
    assert!(!e.contains('\n'));
}
