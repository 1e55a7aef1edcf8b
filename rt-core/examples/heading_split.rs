//! Diagnosis: where a control recording's base turns, against what the follower asked for. From
//! the recorded ticks alone (no replay): the commanded base yaw rate and wheel rates, the state,
//! `control/status`'s waypoint index and the `plan` and `headings` inputs.
//!
//! Prints the share of ticks with level-3 feature headings, and the base's commanded yaw and wheel
//! rotation split by where the robot was: within `dist_tolerance` of a must-reach-heading waypoint
//! (turning to it on arrival, as the paper's A does), elsewhere standing (< 0.05 m/s), and
//! elsewhere moving. Then, per must-reach waypoint reached, the camera heading's error when the
//! robot first came within `dist_tolerance` of it: the turn left on arrival.
//!
//! `cargo run --release -p rt-core --example heading_split -- RUN_DIR/control.mcap`

use model::angle::wrap;
use model::config::Config;
use model::kinematics::OmniKinematics;
use nalgebra::Vector3;
use publishers::msg::plan::Plan;
use publishers::recorder::Recording;
use rt_core::replay::recorded::{Item, Ticks};
use rt_core::replay::recording_info;

/// Turning of one kind of place: base yaw commanded (rad), wheel rotation commanded (rad), ticks.
#[derive(Default)]
struct Share {
    yaw: f64,
    wheel: f64,
    ticks: u64,
}

fn main() {
    let path = std::env::args().nth(1).expect("control.mcap");
    let rec = Recording::open(&path).expect("recording");
    let info = recording_info(&rec.messages).expect("info");
    let config = Config::from_resolved_toml("info", &info.config_toml).expect("config");
    let kin = OmniKinematics::from_config(&config.robot);
    let tol = config.nmpc.dist_tolerance;
    let dt = config.nmpc.solve_period;

    let mut plan: Option<Plan> = None;
    let (mut ticks, mut with_features) = (0u64, 0u64);
    let (mut arriving, mut standing, mut moving) =
        (Share::default(), Share::default(), Share::default());
    // Per must-reach waypoint (plan id, index): heading error on first coming within tol.
    let mut current: Option<(u64, u32, Option<f64>)> = None;
    let mut arrivals: Vec<f64> = Vec::new();
    let mut feature_count = 0u32;
    for item in Ticks::new(&rec.messages) {
        let Ok(Item::Tick(tick)) = item else { continue };
        if let Some(p) = tick.inputs.plan {
            plan = Some(p);
        }
        if let Some(h) = tick.inputs.headings {
            feature_count = h.count;
        }
        let (Some(c), Some(s), Some(st)) = (
            tick.outputs.command,
            tick.outputs.state,
            tick.outputs.status,
        ) else {
            continue;
        };
        ticks += 1;
        if feature_count > 0 {
            with_features += 1;
        }
        let w = c.wheel_rates;
        let b = kin.body_twist_from_wheel_rates(&Vector3::new(w[0], w[1], w[2]));
        let wheel = w.iter().map(|r| r.abs()).sum::<f64>() * dt;
        let yaw = b[2].abs() * dt;
        let speed = s.robot_twist[0].hypot(s.robot_twist[1]);
        let camera_yaw = s.robot_pose[2] + s.camera_angle;
        let wp = plan
            .as_ref()
            .filter(|p| p.plan_id == st.plan_id)
            .and_then(|p| p.waypoints().get(st.waypoint_index as usize).copied());
        let near_must_reach = wp.filter(|w| {
            w.must_reach_heading != 0
                && (w.position[0] - s.robot_pose[0]).hypot(w.position[1] - s.robot_pose[1]) < tol
        });
        let share = if near_must_reach.is_some() {
            &mut arriving
        } else if speed < 0.05 {
            &mut standing
        } else {
            &mut moving
        };
        share.yaw += yaw;
        share.wheel += wheel;
        share.ticks += 1;

        let key = (st.plan_id, st.waypoint_index);
        if current.is_none_or(|(p, i, _)| (p, i) != key) {
            if let Some((_, _, Some(e))) = current {
                arrivals.push(e);
            }
            current = Some((key.0, key.1, None));
        }
        if let (Some(w), Some((_, _, first @ None))) = (near_must_reach, current.as_mut()) {
            *first = Some(wrap(camera_yaw - w.heading).abs());
        }
    }
    let total_yaw = arriving.yaw + standing.yaw + moving.yaw;
    let total_wheel = arriving.wheel + standing.wheel + moving.wheel;
    println!("{path}");
    println!(
        "ticks {ticks}, with feature headings {:.1} %",
        100.0 * with_features as f64 / ticks.max(1) as f64
    );
    for (name, s) in [
        ("at a must-reach waypoint", &arriving),
        ("standing elsewhere", &standing),
        ("moving", &moving),
    ] {
        println!(
            "{name:>26}: {:5.1} % of ticks, base yaw {:6.1} rad ({:4.1} %), wheel {:7.0} rad ({:4.1} %), {:5.1} rad wheel per rad yaw",
            100.0 * s.ticks as f64 / ticks.max(1) as f64,
            s.yaw,
            100.0 * s.yaw / total_yaw.max(1e-12),
            s.wheel,
            100.0 * s.wheel / total_wheel.max(1e-12),
            s.wheel / s.yaw.max(1e-12),
        );
    }
    arrivals.sort_by(f64::total_cmp);
    let q = |f: f64| {
        arrivals
            .get(((arrivals.len() as f64 - 1.0) * f).round() as usize)
            .copied()
            .unwrap_or(f64::NAN)
    };
    println!(
        "must-reach waypoints reached: {}, heading error on arrival median {:.2} rad, p90 {:.2}, sum {:.1} rad",
        arrivals.len(),
        q(0.5),
        q(0.9),
        arrivals.iter().sum::<f64>()
    );
}
