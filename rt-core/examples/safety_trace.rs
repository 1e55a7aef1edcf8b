//! Diagnosis: replays a control recording and prints, for each tick between FROM and TO (s from
//! the first keyframe), the estimated position, the NMPC's first control and status, how many
//! obstacle points the NMPC got, the three nearest points of the planner's latest `obstacles`
//! message, the safety layer's interventions on that tick and the wheel command. Issue 16 found
//! the small house's wall contacts with it.
//!
//! `cargo run --release -p rt-core --example safety_trace -- RUN_DIR/control.mcap FROM TO`
use model::config::Config;
use publishers::recorder::Recording;
use rt_core::executive::keyframe::KEYFRAME_TOPIC;
use rt_core::node::ControlNode;
use rt_core::replay::recorded::{Item, Ticks};
use rt_core::replay::recording_info;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rec = Recording::open(&args[1]).expect("recording");
    let from: f64 = args[2].parse().unwrap();
    let to: f64 = args[3].parse().unwrap();
    let info = recording_info(&rec.messages).expect("info");
    let config = Config::from_resolved_toml("info", &info.config_toml).expect("config");
    let mut node =
        ControlNode::new(&config, info.initial_pose, info.initial_camera_angle).expect("node");
    let t0 = rec
        .messages
        .iter()
        .find(|m| m.topic == KEYFRAME_TOPIC)
        .map(|m| m.stamp_ns)
        .unwrap();
    let mut started = false;
    let mut last_obs: Vec<[f64; 2]> = Vec::new();
    let mut prev = node.counters();
    for item in Ticks::new(&rec.messages) {
        let Item::Tick(tick) = item.expect("tick") else {
            continue;
        };
        if !started {
            let Some(k) = &tick.keyframe else { continue };
            node.restore_state(k.state_bytes().unwrap())
                .expect("restore");
            started = true;
        }
        let r = &tick.record;
        let t = (r.release_ns - t0) as f64 * 1e-9;
        let inputs = tick.inputs.as_inputs();
        if let Some(o) = inputs.obstacles {
            last_obs = o.obstacles().iter().map(|p| p.position).collect();
        }
        node.estimate(r.node_now_ns, &inputs);
        let out = *node.control(r.node_now_ns, &r.replay_budget());
        let c = node.counters();
        if t < from || t > to {
            prev = c;
            continue;
        }
        let (u0, status) = match out.solve {
            Some(s) => (s.u0, format!("{:?}", s.status)),
            None => ([0.0; 4], "-".into()),
        };
        let inp = node.last_nmpc_input().copied();
        let (px, py) = inp.map(|i| (i.state[0], i.state[1])).unwrap_or((0.0, 0.0));
        let mut near: Vec<(f64, [f64; 2])> = last_obs
            .iter()
            .map(|p| (((p[0] - px).hypot(p[1] - py)), *p))
            .collect();
        near.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
        println!(
            "t {t:.2} p [{px:.3} {py:.3}] u0 [{:+.3} {:+.3} {:+.3} {:+.3}] {status} nmpc_obs {} raw_near {:?} stop+{} scale+{} wheel {:?}",
            u0[0],
            u0[1],
            u0[2],
            u0[3],
            out.active_obstacles,
            near.iter()
                .take(3)
                .map(|(d, p)| format!("{d:.3}@({:.2},{:.2})", p[0], p[1]))
                .collect::<Vec<_>>(),
            c.safety_stopped - prev.safety_stopped,
            c.safety_scaled - prev.safety_scaled,
            out.command.wheel_rates
        );
        prev = c;
    }
}
