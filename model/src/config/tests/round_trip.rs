//! `Config::to_toml_string` writes a scenario file that loads back to an equal configuration.

use super::super::{Config, Scenario};
use super::{all_scenarios, resolve_with, user};

fn reload(config: &Config) -> Config {
    let text = config.to_toml_string();
    resolve_with(vec![], Some(user("run/config.toml", &text)))
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
}

#[test]
fn every_scenario_round_trips() {
    for scenario in all_scenarios() {
        let config = Config::default_for(scenario);
        assert_eq!(reload(&config), config, "{scenario}");
    }
}

#[test]
fn changed_values_round_trip_exactly() {
    let mut config = Config::default_for(Scenario::Y0Nc);
    config.nmpc.q_x = 0.1 + 0.2;
    config.rt.cpu_affinity = vec![3, 1];
    config.estimation.robot_ekf.loc_fix.fuse.clear();
    config.sensors.imu.gyro_drift = 1.234_567_890_123e-7;
    let reloaded = reload(&config);
    assert_eq!(reloaded.nmpc.q_x.to_bits(), config.nmpc.q_x.to_bits());
    assert_eq!(reloaded, config);
}

#[test]
fn from_resolved_toml_gives_back_the_configuration_and_names_the_source_in_errors() {
    let mut config = Config::default_for(Scenario::OcNc);
    config.nmpc.q_x = 0.1 + 0.2;
    let text = config.to_toml_string();
    let loaded = Config::from_resolved_toml("control.mcap rt/info", &text).unwrap();
    assert_eq!(loaded, config);
    assert_eq!(loaded.nmpc.q_x.to_bits(), config.nmpc.q_x.to_bits());

    let broken = text.replacen("q_x = ", "q_x = -", 1);
    let err = Config::from_resolved_toml("control.mcap rt/info", &broken).unwrap_err();
    let line = err.to_string();
    assert!(line.starts_with("control.mcap rt/info:"), "{line}");
    assert!(line.contains("q_x"), "{line}");
}
