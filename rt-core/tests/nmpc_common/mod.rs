//! Shared by the NMPC integration tests: settings per scenario and the exact plant.

#![allow(dead_code)]

use model::config::{Config, Scenario};
use rt_core::nmpc::{Nmpc, NmpcSettings};

/// The scenario's NMPC config.
pub fn config(scenario: Scenario) -> model::config::NmpcConfig {
    Config::default_for(scenario).nmpc
}

/// An NMPC for `scenario` with the config edited by `edit`.
pub fn nmpc_with(scenario: Scenario, edit: impl FnOnce(&mut model::config::NmpcConfig)) -> Nmpc {
    let mut c = config(scenario);
    edit(&mut c);
    Nmpc::new(NmpcSettings::from_config(&c).expect("valid settings")).expect("solver set up")
}

/// The true kinematics (reference §2.1), state [x, y, θ, ψ_c], integrated with `substeps` RK4
/// steps over `t` seconds under the constant command u.
pub fn plant(x: [f64; 4], u: [f64; 4], t: f64, substeps: usize) -> [f64; 4] {
    let f = |x: [f64; 4]| {
        let (s, c) = x[2].sin_cos();
        [u[0] * c - u[1] * s, u[0] * s + u[1] * c, u[2], u[2] + u[3]]
    };
    let h = t / substeps as f64;
    let mut x = x;
    for _ in 0..substeps {
        let add = |x: [f64; 4], k: [f64; 4], a: f64| std::array::from_fn(|i| x[i] + a * k[i]);
        let k1 = f(x);
        let k2 = f(add(x, k1, h / 2.0));
        let k3 = f(add(x, k2, h / 2.0));
        let k4 = f(add(x, k3, h));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    x
}

/// Wraps into (−π, π].
pub fn wrap(a: f64) -> f64 {
    rt_core::nmpc::residuals::wrap(a)
}
