//! Each scenario resolves to its column of the paper's Table I.

use std::collections::BTreeSet;

use super::super::document::Document;
use super::super::{Config, Scenario, embedded};
use super::all_scenarios;

/// (scenario, v_y_max, v_yaw_rob_max, v_yaw_cam_max, q_yaw_robot, dist_tolerance, merged)
const TABLE_ONE: [(Scenario, f64, f64, f64, f64, f64, bool); 8] = [
    (Scenario::A, 1.0, 1.0, 0.0, 0.0, 0.2, true),
    (Scenario::ANc, 1.0, 1.0, 0.0, 0.0, 0.2, false),
    (Scenario::Hh, 1.0, 1.0, 1.0, 0.0, 0.2, true),
    (Scenario::HhNc, 1.0, 1.0, 1.0, 0.0, 0.2, false),
    (Scenario::Oc, 1.0, 0.0, 1.0, 0.0, 0.2, true),
    (Scenario::OcNc, 1.0, 0.0, 1.0, 0.0, 0.2, false),
    (Scenario::Y0, 0.0, 1.0, 1.0, 50.0, 0.35, true),
    (Scenario::Y0Nc, 0.0, 1.0, 1.0, 50.0, 0.35, false),
];

#[test]
fn each_scenario_resolves_to_its_table_one_column() {
    for (scenario, v_y, yaw_rob, yaw_cam, q_yaw_robot, dist_tolerance, merged) in TABLE_ONE {
        let config = Config::default_for(scenario);
        let nmpc = &config.nmpc;
        assert_eq!(config.scenario, scenario);
        assert_eq!(nmpc.v_y_max, v_y, "{scenario} v_y_max");
        assert_eq!(nmpc.v_yaw_rob_max, yaw_rob, "{scenario} v_yaw_rob_max");
        assert_eq!(nmpc.v_yaw_cam_max, yaw_cam, "{scenario} v_yaw_cam_max");
        assert_eq!(nmpc.q_yaw_robot, q_yaw_robot, "{scenario} q_yaw_robot");
        assert_eq!(
            nmpc.dist_tolerance, dist_tolerance,
            "{scenario} dist_tolerance"
        );
        assert_eq!(config.estimation.merged, merged, "{scenario} merged");
        // What no scenario varies stays at the paper's common limits.
        assert_eq!(
            (nmpc.v_x_max, nmpc.v_tr_max, nmpc.v_rot_max),
            (1.0, 1.0, 1.0)
        );
    }
}

#[test]
fn nc_scenarios_differ_from_their_pair_only_in_merged() {
    for (merged, nc) in [
        (Scenario::A, Scenario::ANc),
        (Scenario::Hh, Scenario::HhNc),
        (Scenario::Oc, Scenario::OcNc),
        (Scenario::Y0, Scenario::Y0Nc),
    ] {
        let mut expected = Config::default_for(merged);
        expected.estimation.merged = false;
        expected.scenario = nc;
        assert_eq!(Config::default_for(nc), expected);
    }
}

/// Every overlay sets the same keys, so that each file reads as one full row of the table.
#[test]
fn every_overlay_sets_the_same_keys() {
    let keys = |scenario: Scenario| -> BTreeSet<Vec<String>> {
        let file = embedded::scenario(scenario);
        Document::parse(file.name, file.text)
            .unwrap()
            .keys
            .into_keys()
            .collect()
    };
    let first = keys(Scenario::A);
    for scenario in all_scenarios() {
        assert_eq!(keys(scenario), first, "{scenario}");
    }
}

#[test]
fn names_round_trip_and_unknown_names_are_none() {
    for scenario in all_scenarios() {
        assert_eq!(Scenario::from_name(scenario.name()), Some(scenario));
        assert_eq!(scenario.to_string(), scenario.name());
    }
    assert_eq!(Scenario::from_name("HH"), None);
    assert_eq!(Scenario::from_name("zz"), None);
    assert_eq!(Scenario::default(), Scenario::Hh);
}
