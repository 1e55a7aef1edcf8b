//! The route-mode planner node: plan publication and retries, obstacles, rates, validity and
//! determinism.

use model::config::{Config, Scenario};
use planner::node::{PlannerInputs, PlannerOutputs};
use planner::obstacles::ObstacleTracker;
use planner::route::Route;
use planner::route_mode::RoutePlanner;
use publishers::Message;
use publishers::msg::control::{ControlState, ControlStatus};
use publishers::msg::diagnostics::NodeId;
use publishers::msg::scan::{SCAN_BEAMS, Scan};
use publishers::msg::state::State;

const MS: u64 = 1_000_000;
const S: u64 = 1_000 * MS;

fn config() -> Config {
    Config::default_for(Scenario::Hh)
}

fn route() -> Route {
    let mut text = String::from("name = \"six\"\n");
    for i in 0..6 {
        text.push_str(&format!(
            "[[waypoint]]\nx = {}.5\ny = 1.0\nheading_deg = {}.0\nreach_heading = {}\n",
            i,
            i * 30,
            i % 2 == 0
        ));
    }
    Route::parse("six.toml", &text).unwrap()
}

fn status(stamp: u64, seq: u64, plan_id: u64, index: u32, state: ControlState) -> ControlStatus {
    let mut s: ControlStatus = bytemuck::Zeroable::zeroed();
    s.header.stamp_ns = stamp;
    s.header.seq = seq;
    s.plan_id = plan_id;
    s.waypoint_index = index;
    s.state = state as u32;
    s
}

fn state_at(stamp: u64, pose: [f64; 3]) -> State {
    let mut s: State = bytemuck::Zeroable::zeroed();
    s.header.stamp_ns = stamp;
    s.robot_pose = pose;
    s.merged_pose = pose;
    s
}

fn empty_scan(stamp: u64) -> Scan {
    let mut s: Scan = bytemuck::Zeroable::zeroed();
    s.header.stamp_ns = stamp;
    s.angle_min = -std::f64::consts::PI + std::f64::consts::PI / 180.0;
    s.angle_increment = std::f64::consts::PI / 180.0;
    s.range_min = 0.1;
    s.range_max = 50.0;
    s.count = SCAN_BEAMS as u32;
    s.ranges = [f64::INFINITY; SCAN_BEAMS];
    s
}

fn check_valid(out: &PlannerOutputs) {
    if let Some(m) = &out.plan {
        m.validate().unwrap();
    }
    if let Some(m) = &out.obstacles {
        m.validate().unwrap();
    }
    if let Some(m) = &out.headings {
        m.validate().unwrap();
    }
    if let Some(m) = &out.diagnostics {
        m.validate().unwrap();
    }
}

#[test]
fn the_first_step_publishes_plan_1_with_the_routes_waypoints() {
    let route = route();
    let mut node = RoutePlanner::new(&config(), route.clone()).unwrap();
    let out = node.step(5 * MS, PlannerInputs::default()).clone();
    check_valid(&out);
    let plan = out.plan.expect("plan on the first step");
    assert_eq!(plan.plan_id, 1);
    assert_eq!(plan.header.stamp_ns, 5 * MS);
    assert_eq!(plan.header.seq, 0);
    let mut expected = route.to_plan(1);
    expected.header = plan.header;
    assert_eq!(plan, expected);
    assert_eq!(plan.count, 6);
    // Latched: not again without a reason.
    for k in 1..50 {
        assert!(
            node.step(5 * MS + k * 20 * MS, PlannerInputs::default())
                .plan
                .is_none()
        );
    }
    assert_eq!(node.plans_sent(), 1);
}

#[test]
fn obstacles_are_the_trackers_list_of_the_scan_in_the_odometry_frame() {
    let mut node = RoutePlanner::new(&config(), route()).unwrap();
    // Before a scan and a state: an empty list still goes out.
    let out = node.step(0, PlannerInputs::default());
    let obstacles = out.obstacles.expect("obstacles on the first step");
    assert_eq!(obstacles.count, 0);
    obstacles.validate().unwrap();

    // A wall 1 m in front of the robot (body x = 1, |y| ≤ 1.5), seen by every beam that meets it.
    let mut scan = empty_scan(90 * MS);
    for i in 0..SCAN_BEAMS {
        let b = scan.angle_min + i as f64 * scan.angle_increment;
        if b.cos() > 0.0 && (b.tan()).abs() <= 1.5 {
            scan.ranges[i] = 1.0 / b.cos();
        }
    }
    let pose = [2.0, -1.0, 0.5];
    let state = state_at(95 * MS, pose);
    let inputs = PlannerInputs {
        scan: Some(&scan),
        state: Some(&state),
        status: None,
        camera: None,
    };
    let out = node.step(100 * MS, inputs).clone();
    check_valid(&out);
    let obstacles = out.obstacles.expect("obstacles at 10 Hz");
    // The exploring planner's tracker, fed the same scan at the same pose, gives the same list,
    // looking ahead along the route from its first waypoint (no status yet).
    let mut tracker = ObstacleTracker::new(&config()).unwrap();
    tracker.offer_scan(&scan, pose);
    let along = |from: usize| {
        route().waypoints[from..]
            .iter()
            .map(|w| w.position)
            .collect::<Vec<_>>()
    };
    let mut want = tracker.obstacles(100 * MS, pose, along(0));
    let still = tracker.obstacles(100 * MS, pose, []);
    assert_ne!(
        want.as_bytes(),
        still.as_bytes(),
        "the route ahead is passed on"
    );
    want.header = obstacles.header;
    assert_eq!(obstacles.as_bytes(), want.as_bytes());
    // Once the control node reports heading to waypoint 4, the look-ahead starts there.
    let later = PlannerInputs {
        scan: None,
        state: None,
        status: Some(&status(150 * MS, 1, 1, 4, ControlState::Operating)),
        camera: None,
    };
    let from_4 = node
        .step(200 * MS, later)
        .obstacles
        .expect("obstacles at 10 Hz");
    let mut want_4 = tracker.obstacles(200 * MS, pose, along(4));
    assert_ne!(
        want_4.as_bytes(),
        want.as_bytes(),
        "waypoint 4 looks elsewhere"
    );
    want_4.header = from_4.header;
    assert_eq!(from_4.as_bytes(), want_4.as_bytes());
    // Not the ten nearest returns (which crowd round the foot of the wall): the wall's nearest
    // point comes first, 1 m straight ahead in the odometry frame, and its end points are listed.
    assert!(obstacles.count >= 3, "{}", obstacles.count);
    let (s, c) = pose[2].sin_cos();
    let ahead = [pose[0] + c, pose[1] + s];
    let first = obstacles.obstacles[0].position;
    assert!(
        (first[0] - ahead[0]).hypot(first[1] - ahead[1]) < 0.02,
        "{first:?} vs {ahead:?}"
    );
    let far = obstacles
        .obstacles()
        .iter()
        .map(|o| (o.position[0] - pose[0]).hypot(o.position[1] - pose[1]))
        .fold(0.0, f64::max);
    assert!(
        far > 1.7,
        "the wall's ends (1.8 m away) are listed: farthest {far}"
    );
}

#[test]
fn invalid_at_waypoint_3_triggers_plan_2_from_waypoint_3_at_most_once_a_second() {
    let route = route();
    let mut node = RoutePlanner::new(&config(), route.clone()).unwrap();
    let first = node.step(0, PlannerInputs::default()).plan.unwrap();
    assert_eq!(first.plan_id, 1);
    // The control node follows plan 1 and fails at waypoint 3, 1.5 s later.
    let bad = status(1500 * MS, 0, 1, 3, ControlState::Invalid);
    let out = node
        .step(
            1500 * MS,
            PlannerInputs {
                status: Some(&bad),
                ..Default::default()
            },
        )
        .clone();
    check_valid(&out);
    let plan = out.plan.expect("a retry plan");
    assert_eq!(plan.plan_id, 2);
    assert_eq!(plan.header.seq, 1);
    assert_eq!(plan.count, 3);
    let mut expected = route.to_plan_from(2, 3);
    expected.header = plan.header;
    assert_eq!(plan, expected);
    assert_eq!(plan.waypoints[0].position, route.waypoints[3].position);

    // Plan 2 fails at once, at its waypoint 1 (route waypoint 4): not before 1 s has passed.
    let mut seq = 1;
    let mut sent = Vec::new();
    for k in 1..=150u64 {
        let t = 1500 * MS + k * 10 * MS;
        let st = status(t, seq, 2, 1, ControlState::Oscillating);
        seq += 1;
        if let Some(p) = node
            .step(
                t,
                PlannerInputs {
                    status: Some(&st),
                    ..Default::default()
                },
            )
            .plan
        {
            sent.push((t, p));
        }
    }
    assert_eq!(
        sent.len(),
        1,
        "{:?}",
        sent.iter().map(|s| s.0).collect::<Vec<_>>()
    );
    let (t, p) = sent[0];
    assert_eq!(t, 2500 * MS);
    assert_eq!(p.plan_id, 3);
    assert_eq!(p.waypoints[0].position, route.waypoints[4].position);
    assert_eq!(p.count, 2);
    // A stale status for an old plan does nothing.
    let old = status(4000 * MS, seq, 1, 0, ControlState::Invalid);
    assert!(
        node.step(
            4000 * MS,
            PlannerInputs {
                status: Some(&old),
                ..Default::default()
            }
        )
        .plan
        .is_none()
    );
}

#[test]
fn a_request_inside_the_second_is_dropped_if_the_control_node_recovers() {
    let mut node = RoutePlanner::new(&config(), route()).unwrap();
    node.step(0, PlannerInputs::default());
    let bad = status(200 * MS, 0, 1, 2, ControlState::Invalid);
    assert!(
        node.step(
            200 * MS,
            PlannerInputs {
                status: Some(&bad),
                ..Default::default()
            }
        )
        .plan
        .is_none()
    );
    let ok = status(300 * MS, 1, 1, 2, ControlState::Operating);
    node.step(
        300 * MS,
        PlannerInputs {
            status: Some(&ok),
            ..Default::default()
        },
    );
    for k in 0..30 {
        assert!(
            node.step(1000 * MS + k * 100 * MS, PlannerInputs::default())
                .plan
                .is_none()
        );
    }
    assert_eq!(node.plan_id(), 1);
}

#[test]
fn reached_at_the_last_waypoint_ends_the_route() {
    let mut node = RoutePlanner::new(&config(), route()).unwrap();
    node.step(0, PlannerInputs::default());
    // REACHED at an intermediate waypoint is not the end.
    let mid = status(S, 0, 1, 2, ControlState::Reached);
    node.step(
        S,
        PlannerInputs {
            status: Some(&mid),
            ..Default::default()
        },
    );
    assert!(!node.done());
    let end = status(2 * S, 1, 1, 5, ControlState::Reached);
    node.step(
        2 * S,
        PlannerInputs {
            status: Some(&end),
            ..Default::default()
        },
    );
    assert!(node.done());
    // Failures reported afterwards do not bring the plan back.
    for k in 0..30u64 {
        let t = 3 * S + k * 200 * MS;
        let bad = status(t, 2 + k, 1, 5, ControlState::Invalid);
        let out = node.step(
            t,
            PlannerInputs {
                status: Some(&bad),
                ..Default::default()
            },
        );
        assert!(out.plan.is_none());
        assert!(out.obstacles.is_some(), "obstacles keep going at t = {t}");
    }
    assert_eq!(node.plans_sent(), 1);
}

#[test]
fn messages_go_out_at_their_rates_with_increasing_seq() {
    let mut node = RoutePlanner::new(&config(), route()).unwrap();
    let (mut obstacles, mut headings, mut diagnostics) = (Vec::new(), Vec::new(), Vec::new());
    // 5 s of 1 kHz steps.
    for k in 0..5000u64 {
        let t = 7 * MS + k * MS;
        let out = node.step(t, PlannerInputs::default()).clone();
        check_valid(&out);
        if let Some(m) = out.obstacles {
            obstacles.push(m.header);
        }
        if let Some(m) = out.headings {
            assert_eq!(m.count, 0);
            headings.push(m.header);
        }
        if let Some(m) = out.diagnostics {
            assert_eq!(m.node, NodeId::Planner as u32);
            diagnostics.push(m.header);
        }
    }
    assert_eq!(obstacles.len(), 50);
    assert_eq!(headings.len(), 50);
    assert_eq!(diagnostics.len(), 5);
    for list in [&obstacles, &headings, &diagnostics] {
        for (i, h) in list.iter().enumerate() {
            assert_eq!(h.seq, i as u64);
        }
        assert!(list.windows(2).all(|w| w[1].stamp_ns > w[0].stamp_ns));
    }
    // 10 Hz: every 100 ms from the first step.
    assert!(
        obstacles
            .iter()
            .enumerate()
            .all(|(i, h)| h.stamp_ns == 7 * MS + i as u64 * 100 * MS)
    );
    assert!(
        diagnostics
            .iter()
            .enumerate()
            .all(|(i, h)| h.stamp_ns == 7 * MS + i as u64 * S)
    );
}

#[test]
fn diagnostics_count_received_and_rejected_inputs() {
    let mut node = RoutePlanner::new(&config(), route()).unwrap();
    node.step(0, PlannerInputs::default());
    let good = state_at(10 * MS, [1.0, 1.0, 0.0]);
    let mut nan = state_at(20 * MS, [1.0, 1.0, 0.0]);
    nan.header.seq = 1;
    nan.robot_pose[0] = f64::NAN;
    let mut back = state_at(5 * MS, [1.0, 1.0, 0.0]);
    back.header.seq = 2;
    node.step(
        10 * MS,
        PlannerInputs {
            state: Some(&good),
            ..Default::default()
        },
    );
    node.step(
        20 * MS,
        PlannerInputs {
            state: Some(&nan),
            ..Default::default()
        },
    );
    node.step(
        30 * MS,
        PlannerInputs {
            state: Some(&back),
            ..Default::default()
        },
    );
    // The same sample again is neither counted nor rejected.
    node.step(
        40 * MS,
        PlannerInputs {
            state: Some(&good),
            ..Default::default()
        },
    );
    let d = node
        .step(S, PlannerInputs::default())
        .diagnostics
        .expect("diagnostics at 1 s");
    assert_eq!((d.received, d.rejected), (1, 2));
    assert_eq!(d.header.seq, 1);
}

#[test]
fn same_inputs_give_byte_identical_outputs() {
    fn run() -> Vec<u8> {
        let mut node = RoutePlanner::new(&config(), route()).unwrap();
        let mut bytes = Vec::new();
        let mut scan = empty_scan(0);
        for i in 0..SCAN_BEAMS {
            if i % 7 != 0 {
                scan.ranges[i] = 0.5 + ((i * 37) % 100) as f64 * 0.03;
            }
        }
        for k in 0..3000u64 {
            let t = k * MS;
            scan.header.stamp_ns = t;
            scan.header.seq = k / 100;
            let state = state_at(t, [1.0 + k as f64 * 1e-3, 2.0, 0.3]);
            let mut st = status(
                t,
                k,
                node.plan_id(),
                (k / 700) as u32,
                ControlState::Operating,
            );
            if k % 900 == 450 {
                st.state = ControlState::Oscillating as u32;
            }
            let mut state_m = state;
            state_m.header.seq = k;
            let out = node.step(
                t,
                PlannerInputs {
                    scan: (k % 100 == 0).then_some(&scan),
                    state: (k % 4 == 0).then_some(&state_m),
                    status: Some(&st),
                    camera: None,
                },
            );
            for m in [
                out.plan.as_ref().map(|m| m.as_bytes()),
                out.obstacles.as_ref().map(|m| m.as_bytes()),
                out.headings.as_ref().map(|m| m.as_bytes()),
                out.diagnostics.as_ref().map(|m| m.as_bytes()),
            ] {
                match m {
                    Some(b) => bytes.extend_from_slice(b),
                    None => bytes.push(0xAA),
                }
            }
        }
        assert!(node.plans_sent() > 1, "the run exercises retries");
        bytes
    }
    assert_eq!(run(), run());
}
