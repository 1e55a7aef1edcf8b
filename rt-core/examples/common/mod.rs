//! What the replay diagnoses share: a recording's control node restored at its first keyframe,
//! and each tick from there with its time from that keyframe.
use model::config::Config;
use publishers::recorder::Recording;
use rt_core::executive::keyframe::KEYFRAME_TOPIC;
use rt_core::node::ControlNode;
use rt_core::replay::recorded::{Item, RecordedTick, Ticks};
use rt_core::replay::recording_info;

/// Opens the recording at `path`, builds its node from the recorded config and pose, restores
/// it at the first keyframe and calls `each(node, t, tick)` for that tick and every one after,
/// `t` in s from the keyframe. `each` steps the node itself, so it can look before and after.
pub fn replay_from_first_keyframe(
    path: &str,
    mut each: impl FnMut(&mut ControlNode, f64, &RecordedTick),
) {
    let rec = Recording::open(path).expect("recording");
    let info = recording_info(&rec.messages).expect("info");
    let config = Config::from_resolved_toml("info", &info.config_toml).expect("config");
    let mut node =
        ControlNode::new(&config, info.initial_pose, info.initial_camera_angle).expect("node");
    let t0 = rec
        .messages
        .iter()
        .find(|m| m.topic == KEYFRAME_TOPIC)
        .map(|m| m.stamp_ns)
        .expect("a keyframe");
    let mut started = false;
    for item in Ticks::new(&rec.messages) {
        let Item::Tick(tick) = item.expect("tick") else {
            continue;
        };
        if !started {
            let Some(k) = &tick.keyframe else { continue };
            node.restore_state(k.state_bytes().expect("keyframe"))
                .expect("restore");
            started = true;
        }
        let t = (tick.record.release_ns - t0) as f64 * 1e-9;
        each(&mut node, t, &tick);
    }
}
