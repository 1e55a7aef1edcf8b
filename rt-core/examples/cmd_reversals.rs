//! Diagnosis: counts the sign reversals of the recorded commands of a control recording: ticks
//! where some control's tick-to-tick change reverses the previous one's, both larger than 10 % of
//! the control's range (2 × its limit in the recording's `nmpc` config). The controls are
//! recovered from `cmd/motors` (body twist from the wheel rates, and the joint rate).
//!
//! `cargo run --release -p rt-core --example cmd_reversals -- RUN_DIR/control.mcap [--list]`
//! (`--list`: also each reversal's time in s from the first command, the controls that reversed
//! and the three commands around it).

use model::config::Config;
use model::kinematics::OmniKinematics;
use nalgebra::Vector3;
use publishers::recorder::Recording;
use rt_core::replay::recorded::{Item, Ticks};
use rt_core::replay::recording_info;

fn main() {
    let path = std::env::args().nth(1).expect("control.mcap");
    let list = std::env::args().any(|a| a == "--list");
    let rec = Recording::open(&path).expect("recording");
    let info = recording_info(&rec.messages).expect("info");
    let config = Config::from_resolved_toml("info", &info.config_toml).expect("config");
    let kin = OmniKinematics::from_config(&config.robot);
    let n = &config.nmpc;
    let range = [n.v_x_max, n.v_y_max, n.v_yaw_rob_max, n.v_yaw_cam_max].map(|m| 2.0 * m);
    let mut u: Vec<[f64; 4]> = Vec::new();
    let mut stamps: Vec<u64> = Vec::new();
    for item in Ticks::new(&rec.messages) {
        let Ok(Item::Tick(tick)) = item else { continue };
        let Some(c) = tick.outputs.command else {
            continue;
        };
        let w = c.wheel_rates;
        let b = kin.body_twist_from_wheel_rates(&Vector3::new(w[0], w[1], w[2]));
        u.push([b[0], b[1], b[2], c.joint_rate]);
        stamps.push(c.header.stamp_ns);
    }
    let reversed = |w: &[[f64; 4]], j: usize| {
        let (a, b) = (w[1][j] - w[0][j], w[2][j] - w[1][j]);
        a * b < 0.0 && a.abs() > 0.1 * range[j] && b.abs() > 0.1 * range[j]
    };
    let mut reversals = 0;
    for (k, w) in u.windows(3).enumerate() {
        let which: Vec<usize> = (0..4).filter(|&j| reversed(w, j)).collect();
        if which.is_empty() {
            continue;
        }
        reversals += 1;
        if list {
            let t = (stamps[k + 1] - stamps[0]) as f64 * 1e-9;
            let f = |v: &[f64; 4]| format!("[{:.2} {:.2} {:.2} {:.2}]", v[0], v[1], v[2], v[3]);
            println!(
                "{t:9.2} s controls {which:?}: {} {} {}",
                f(&w[0]),
                f(&w[1]),
                f(&w[2])
            );
        }
    }
    println!(
        "{path}: {} commands, {reversals} reversals ({:.3} %)",
        u.len(),
        100.0 * reversals as f64 / u.len().max(1) as f64
    );
}
