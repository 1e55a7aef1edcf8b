//! The route planner on a transport: ports, latched plan to late subscribers, and resuming after a
//! crash from the last recorded plan.

use model::config::{Config, Scenario};
use planner::process::RouteProcess;
use planner::route::Route;
use planner::route_mode::{ResumePoint, RoutePlanner};
use publishers::msg::control::{ControlState, ControlStatus};
use publishers::msg::plan::Plan;
use publishers::topic;
use publishers::transport::local::LocalTransport;
use publishers::transport::{Publisher, RunId, Subscriber, Transport};

const MS: u64 = 1_000_000;

fn route() -> Route {
    let mut text = String::from("name = \"six\"\n");
    for i in 0..6 {
        text.push_str(&format!(
            "[[waypoint]]\nx = {i}.5\ny = 1.0\nheading_deg = {}.0\nreach_heading = false\n",
            i * 30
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

fn transport() -> LocalTransport {
    LocalTransport::new(&RunId::new("route-process").unwrap())
}

fn config() -> Config {
    Config::default_for(Scenario::Hh)
}

fn all_plans(sub: &mut impl Subscriber<Plan>) -> Vec<Plan> {
    let mut plans = Vec::new();
    sub.drain(16, |p| plans.push(*p)).unwrap();
    plans
}

#[test]
fn plan_1_goes_out_and_reaches_a_late_subscriber() {
    let t = transport();
    let mut early = t.subscriber(topic::PLAN).unwrap();
    let mut obstacles = t.subscriber(topic::OBSTACLES).unwrap();
    let mut process =
        RouteProcess::new(RoutePlanner::new(&config(), route()).unwrap(), &t).unwrap();
    process.step(10 * MS).unwrap();
    let plans = all_plans(&mut early);
    assert_eq!(plans.len(), 1);
    assert_eq!(plans[0].plan_id, 1);
    assert_eq!(plans[0].count, 6);
    assert_eq!(obstacles.latest().unwrap().map(|o| o.count), Some(0));

    // A subscriber that appears later (a restarted rt-core) gets the latched plan on the next
    // step, without a new plan being made.
    let mut late = t.subscriber(topic::PLAN).unwrap();
    process.step(20 * MS).unwrap();
    let plans = all_plans(&mut late);
    assert_eq!(plans.iter().map(|p| p.plan_id).collect::<Vec<_>>(), [1]);
    assert!(all_plans(&mut early).is_empty());
    assert_eq!(process.planner().plans_sent(), 1);
}

fn resumed(resume: ResumePoint, reply: Option<ControlStatus>) -> (Vec<Plan>, Vec<Plan>) {
    let t = transport();
    let mut plans = t.subscriber(topic::PLAN).unwrap();
    let mut status_pub = t.publisher(topic::CONTROL_STATUS).unwrap();
    let mut process = RouteProcess::new(RoutePlanner::new(&config(), route()).unwrap(), &t)
        .unwrap()
        .with_resume(resume);
    // Nothing until the control node has said where it is.
    for k in 1..20 {
        process.step(k * 10 * MS).unwrap();
    }
    let before = all_plans(&mut plans);
    if let Some(s) = reply {
        status_pub.send(&s).unwrap();
    }
    process.step(300 * MS).unwrap();
    process.step(310 * MS).unwrap();
    (before, all_plans(&mut plans))
}

#[test]
fn a_resumed_planner_continues_from_the_waypoint_the_control_node_was_at() {
    let resume = ResumePoint {
        last_plan_id: 3,
        route_index: 2,
    };
    let (before, after) = resumed(
        resume,
        Some(status(295 * MS, 0, 3, 1, ControlState::Operating)),
    );
    assert!(before.is_empty(), "no plan before the first status");
    assert_eq!(after.len(), 1);
    let mut expected = route().to_plan_from(4, 3);
    expected.header = after[0].header;
    assert_eq!(after[0], expected);
}

#[test]
fn a_resumed_planner_restarts_the_last_plan_when_the_status_is_of_another_plan() {
    let resume = ResumePoint {
        last_plan_id: 3,
        route_index: 2,
    };
    // A restarted rt-core has no plan (id 0).
    let (before, after) = resumed(
        resume,
        Some(status(295 * MS, 0, 0, 0, ControlState::Waiting)),
    );
    assert!(before.is_empty());
    assert_eq!(after.len(), 1);
    let mut expected = route().to_plan_from(4, 2);
    expected.header = after[0].header;
    assert_eq!(after[0], expected);
}

#[test]
fn a_resumed_planner_whose_tour_was_finished_sends_nothing() {
    let resume = ResumePoint {
        last_plan_id: 2,
        route_index: 1,
    };
    // Plan 2 had route waypoints 1..6: index 4 is its last.
    let (_, after) = resumed(
        resume,
        Some(status(295 * MS, 0, 2, 4, ControlState::Reached)),
    );
    assert!(after.is_empty());
}

#[test]
fn a_resume_point_without_a_plan_starts_afresh() {
    let resume = ResumePoint {
        last_plan_id: 0,
        route_index: 0,
    };
    let (before, _) = resumed(resume, None);
    assert_eq!(before.iter().map(|p| p.plan_id).collect::<Vec<_>>(), [1]);
}

/// A scratch directory of its own under the system's temporary directory.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("swivel-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write_plans(path: &std::path::Path, plans: &[Plan], crash: bool) {
    use publishers::recorder::{RecordingOptions, RecordingWriter};
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w =
        RecordingWriter::with_options(file, RecordingOptions::with_chunk_size(1024)).unwrap();
    let id = w.add_message_topic(&topic::PLAN).unwrap();
    let obstacles = w.add_message_topic(&topic::OBSTACLES).unwrap();
    for p in plans {
        w.write_message(id, p).unwrap();
    }
    // The writer closes a full chunk at the next message, as the planner's next obstacles do.
    let o: publishers::msg::plan::Obstacles = bytemuck::Zeroable::zeroed();
    w.write_message(obstacles, &o).unwrap();
    if crash {
        // What kill -9 leaves: the flushed chunks, no summary, no footer.
        w.flush().unwrap();
        std::mem::forget(w);
    } else {
        w.finish().unwrap();
    }
}

#[test]
fn the_resume_point_is_the_last_recorded_plan_and_its_route_index() {
    use planner::resume::{recording_path, resume_point};
    let dir = scratch("resume");
    let route = route();
    assert_eq!(resume_point(&dir, 2, &route).unwrap(), None);

    let mut p1 = route.to_plan(1);
    p1.header.stamp_ns = 1;
    let mut p2 = route.to_plan_from(2, 3);
    p2.header.stamp_ns = 2;
    write_plans(&recording_path(&dir, 0), &[p1, p2], false);
    // Incarnation 1 crashed before recording anything: its file is missing.
    assert_eq!(
        resume_point(&dir, 2, &route).unwrap(),
        Some(ResumePoint {
            last_plan_id: 2,
            route_index: 3
        })
    );
    // Incarnation 2 sent plan 3 from route waypoint 4 and was killed.
    let mut p3 = route.to_plan_from(3, 4);
    p3.header.stamp_ns = 3;
    write_plans(&recording_path(&dir, 2), &[p3], true);
    assert_eq!(
        resume_point(&dir, 3, &route).unwrap(),
        Some(ResumePoint {
            last_plan_id: 3,
            route_index: 4
        })
    );
    // Only earlier incarnations count.
    assert_eq!(
        resume_point(&dir, 1, &route).unwrap().unwrap().last_plan_id,
        2
    );

    // A plan of another route is an error, not a silent restart.
    let mut other = route.to_plan(1);
    other.waypoints[0].position[0] += 0.25;
    write_plans(&recording_path(&dir, 0), &[other], false);
    assert!(resume_point(&dir, 1, &route).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}
