//! The configuration's bounds on sensor output match the capacities of the messages that carry it.
//! `model` cannot depend on `publishers`, so the binary, which has both, checks that they agree.

#[test]
fn config_bounds_match_message_capacities() {
    use model::config::sensors as cfg;
    use publishers::msg::{camera, scan};
    assert_eq!(cfg::MAX_SCAN_BEAMS, scan::SCAN_BEAMS);
    assert_eq!(cfg::MAX_SCAN_RANGE, scan::MAX_SCAN_RANGE);
    assert_eq!(cfg::MAX_CAMERA_DEPTH, camera::MAX_CAMERA_DEPTH);
}
