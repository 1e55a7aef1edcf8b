//! Diagnosis: replays a control recording and prints, for each tick between FROM and TO (s from
//! the first keyframe), the estimated pose (x, y, θ), the age of the latest `obstacles` message
//! and the points the node holds (carried through the fixes since it came), and each position
//! fix (`LocFix`) as it arrives, as tab-separated `tick` and `fix` lines for a script to compare
//! with the run's truth.csv and world.
//!
//! `cargo run --release -p rt-core --example obstacle_trace -- RUN_DIR/control.mcap FROM TO`
mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let from: f64 = args[2].parse().expect("FROM in s");
    let to: f64 = args[3].parse().expect("TO in s");
    let mut last_stamp = 0u64;
    common::replay_from_first_keyframe(&args[1], |node, t, tick| {
        let r = &tick.record;
        let inputs = tick.inputs.as_inputs();
        if let Some(o) = inputs.obstacles {
            last_stamp = o.header.stamp_ns;
        }
        node.estimate(r.node_now_ns, &inputs);
        let held: Vec<String> = node
            .held_obstacles()
            .obstacles()
            .iter()
            .map(|p| format!("{:.4},{:.4}", p.position[0], p.position[1]))
            .collect();
        node.control(r.node_now_ns, &r.replay_budget());
        if t < from || t > to {
            return;
        }
        let Some(inp) = node.last_nmpc_input().copied() else {
            return;
        };
        for f in &tick.inputs.loc_fix {
            println!(
                "fix\t{t:.3}\t{:.4}\t{:.4}\t{:.3e}",
                f.position[0], f.position[1], f.position_cov[0]
            );
        }
        println!(
            "tick\t{t:.3}\t{:.4}\t{:.4}\t{:.4}\t{:.3}\t{}",
            inp.state[0],
            inp.state[1],
            inp.state[2],
            (r.node_now_ns.saturating_sub(last_stamp)) as f64 * 1e-9,
            held.join(";")
        );
    });
}
