//! Diagnosis: replays a control recording and prints, for each tick between FROM and TO (s from
//! the first keyframe), the estimated pose (x, y, θ), the age of the latest `obstacles` message
//! and the points the node holds (carried through the fixes since it came), and each position fix (`LocFix`) as it arrives, as tab-separated lines
//! for a script to compare with the run's truth.csv and world (`tick` and `fix` lines).
//!
//! `cargo run --release -p rt-core --example obstacle_trace -- RUN_DIR/control.mcap FROM TO`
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
    let mut last_stamp = 0u64;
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
            last_stamp = o.header.stamp_ns;
        }
        node.estimate(r.node_now_ns, &inputs);
        let last_obs: Vec<[f64; 2]> = node
            .held_obstacles()
            .obstacles()
            .iter()
            .map(|p| p.position)
            .collect();
        let out = *node.control(r.node_now_ns, &r.replay_budget());
        let c = node.counters();
        if t < from || t > to {
            prev = c;
            continue;
        }
        let Some(inp) = node.last_nmpc_input().copied() else {
            continue;
        };
        for f in &tick.inputs.loc_fix {
            println!(
                "fix\t{t:.3}\t{:.4}\t{:.4}\t{:.3e}",
                f.position[0], f.position[1], f.position_cov[0]
            );
        }
        let _ = (&out, &c, &prev);
        let pts: Vec<String> = last_obs
            .iter()
            .map(|p| format!("{:.4},{:.4}", p[0], p[1]))
            .collect();
        println!(
            "tick\t{t:.3}\t{:.4}\t{:.4}\t{:.4}\t{:.3}\t{}",
            inp.state[0],
            inp.state[1],
            inp.state[2],
            (r.node_now_ns.saturating_sub(last_stamp)) as f64 * 1e-9,
            pts.join(";")
        );
        prev = c;
    }
}
