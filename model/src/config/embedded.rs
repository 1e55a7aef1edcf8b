//! The default configuration files, compiled in so the binary works from any directory.

use super::{Scenario, Section};

/// A compiled-in file: the name errors show (its path in the repository) and its text.
pub(crate) struct Embedded {
    pub name: &'static str,
    pub text: &'static str,
}

/// Embeds a file given by its path from the repository root, which is also the name errors show.
macro_rules! embed {
    ($path:literal) => {
        Embedded {
            name: $path,
            text: include_str!(concat!("../../../", $path)),
        }
    };
}

pub(crate) fn section(section: Section) -> Embedded {
    match section {
        Section::Robot => embed!("configs/robot.toml"),
        Section::Sensors => embed!("configs/sensors.toml"),
        Section::Estimation => embed!("configs/estimation.toml"),
        Section::Nmpc => embed!("configs/nmpc.toml"),
        Section::Planner => embed!("configs/planner.toml"),
        Section::Rt => embed!("configs/rt.toml"),
    }
}

pub(crate) fn scenario(scenario: Scenario) -> Embedded {
    match scenario {
        Scenario::A => embed!("configs/scenarios/a.toml"),
        Scenario::ANc => embed!("configs/scenarios/a_nc.toml"),
        Scenario::Hh => embed!("configs/scenarios/hh.toml"),
        Scenario::HhNc => embed!("configs/scenarios/hh_nc.toml"),
        Scenario::Oc => embed!("configs/scenarios/oc.toml"),
        Scenario::OcNc => embed!("configs/scenarios/oc_nc.toml"),
        Scenario::Y0 => embed!("configs/scenarios/y0.toml"),
        Scenario::Y0Nc => embed!("configs/scenarios/y0_nc.toml"),
    }
}
