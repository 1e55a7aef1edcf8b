//! Diagnosis: replays a control recording tick by tick and prints, for each tick that ran the NMPC,
//! the time, the NMPC's input (state, goal, ψ*, wrapped errors), its solution and the first
//! controls of its plan; with `--fixture FROM TO OUT`, also writes the NMPC warm state before the
//! tick at time FROM (s from the first keyframe) and the inputs of the ticks up to TO as JSON.
//!
//! `cargo run --release -p rt-core --example nmpc_dump -- RUN_DIR/control.mcap [FROM TO OUT]`
use rt_core::nmpc::residuals::wrap;

mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let fixture = (args.len() >= 5).then(|| {
        (
            args[2].parse::<f64>().expect("FROM in s"),
            args[3].parse::<f64>().expect("TO in s"),
            args[4].clone(),
        )
    });
    let mut warm_json = None;
    let mut inputs = Vec::new();
    common::replay_from_first_keyframe(&args[1], |node, t, tick| {
        let r = &tick.record;
        if let Some((from, _, _)) = &fixture
            && t >= *from
            && warm_json.is_none()
        {
            warm_json = Some(serde_json::to_value(node.nmpc().warm_state()).unwrap());
        }
        node.estimate(r.node_now_ns, &tick.inputs.as_inputs());
        let out = *node.control(r.node_now_ns, &r.replay_budget());
        let Some(sol) = out.solve else { return };
        let inp = *node.last_nmpc_input().unwrap();
        if let Some((from, to, _)) = &fixture
            && t >= *from
            && t <= *to
        {
            inputs.push(inp);
        }
        let s = inp.state;
        let plan = node.nmpc().predicted_controls();
        let u1 = plan.get(1).copied().unwrap_or_default();
        let xn = node
            .nmpc()
            .predicted_states()
            .last()
            .copied()
            .unwrap_or_default();
        println!(
            "t {t:.3} u [{:+.3} {:+.3} {:+.3} {:+.3}] st {:?} sqp {} ipm {} kkt {:.3e} | x [{:.3} {:.3} {:.4} {:.4}] goal [{:.2} {:.2}] ref {:.4} e_head {:+.4} gamma {:+.4} obs {} | u1 [{:+.3} {:+.3} {:+.3} {:+.3}] eN {:+.4}",
            sol.u0[0],
            sol.u0[1],
            sol.u0[2],
            sol.u0[3],
            sol.status,
            sol.sqp_iterations,
            sol.ipm_iterations,
            sol.kkt,
            s[0],
            s[1],
            s[2],
            s[3],
            inp.goal[0],
            inp.goal[1],
            inp.heading_ref,
            wrap(s[3] - inp.heading_ref),
            wrap(s[3] - s[2]),
            inp.obstacle_count,
            u1[0],
            u1[1],
            u1[2],
            u1[3],
            wrap(xn[3] - inp.heading_ref),
        );
    });
    if let Some((_, _, out)) = fixture {
        let v = serde_json::json!({ "warm": warm_json, "inputs": inputs });
        std::fs::write(&out, serde_json::to_string(&v).unwrap()).unwrap();
        eprintln!("wrote {out} ({} inputs)", inputs.len());
    }
}
