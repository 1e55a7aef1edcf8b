//! Diagnosis: replays a control recording and prints, for each tick between FROM and TO (s from
//! the first keyframe), the estimated position, the NMPC's first control and status, how many
//! obstacle points the NMPC got, the three nearest points of the planner's latest `obstacles`
//! message, the safety layer's interventions on that tick and the wheel command. Issue 16 found
//! the small house's wall contacts with it.
//!
//! `cargo run --release -p rt-core --example safety_trace -- RUN_DIR/control.mcap FROM TO`
mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let from: f64 = args[2].parse().expect("FROM in s");
    let to: f64 = args[3].parse().expect("TO in s");
    let mut last_obs: Vec<[f64; 2]> = Vec::new();
    let mut prev = None;
    common::replay_from_first_keyframe(&args[1], |node, t, tick| {
        let r = &tick.record;
        let inputs = tick.inputs.as_inputs();
        if let Some(o) = inputs.obstacles {
            last_obs = o.obstacles().iter().map(|p| p.position).collect();
        }
        node.estimate(r.node_now_ns, &inputs);
        let out = *node.control(r.node_now_ns, &r.replay_budget());
        let c = node.counters();
        let p = *prev.get_or_insert(c);
        prev = Some(c);
        if t < from || t > to {
            return;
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
            c.safety_stopped - p.safety_stopped,
            c.safety_scaled - p.safety_scaled,
            out.command.wheel_rates
        );
    });
}
