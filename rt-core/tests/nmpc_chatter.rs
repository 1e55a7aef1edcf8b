//! The SQP must not flip between two solutions on consecutive ticks. The fixture holds the NMPC's
//! warm state just before tick 12.33 s of `swivel run --route configs/routes/apartment_tour.toml`
//! (lockstep, HH) and the NMPC inputs of the 8 ticks from there, when a new waypoint 6.4 m away
//! with ψ* = −π/2 arrives (written by `examples/nmpc_dump.rs`). With full Gauss-Newton steps the
//! SQP iterates cycled between two plans, one turning the base (ω_r = −1, ω_c = 0) and one the
//! camera (ω_r = 0, ω_c = −1), with KKT ≈ 1.6e4 at every iteration; five iterations per tick (odd)
//! handed the other plan to the next tick, so `cmd/motors` alternated every tick.

use model::config::{Config, NmpcConfig, Scenario};
use rt_core::nmpc::{Nmpc, NmpcSettings, NmpcWarm, SolveBudget, SolveStatus};
use rt_core::node::NmpcInputCopy;

#[derive(serde::Deserialize)]
struct Fixture {
    warm: NmpcWarm,
    inputs: Vec<NmpcInputCopy>,
}

fn fixture() -> Fixture {
    serde_json::from_str(include_str!("data/chatter_apartment_12_33.json")).expect("fixture")
}

fn nmpc(edit: impl FnOnce(&mut NmpcConfig)) -> Nmpc {
    let mut c = Config::default_for(Scenario::Hh).nmpc;
    edit(&mut c);
    let mut nmpc = Nmpc::new(NmpcSettings::from_config(&c).expect("settings")).expect("solver");
    assert!(nmpc.restore_warm_state(fixture().warm));
    nmpc
}

/// Ticks whose Δu reverses the previous tick's Δu in some control, both larger than 10 % of the
/// control's range (2 × its limit, 1 for every control here).
fn reversals(u: &[[f64; 4]]) -> usize {
    u.windows(3)
        .filter(|w| {
            (0..4).any(|j| {
                let (a, b) = (w[1][j] - w[0][j], w[2][j] - w[1][j]);
                a * b < 0.0 && a.abs() > 0.2 && b.abs() > 0.2
            })
        })
        .count()
}

#[test]
fn captured_ticks_resolved_in_sequence_do_not_alternate() {
    let f = fixture();
    let mut n = nmpc(|_| {});
    let u: Vec<[f64; 4]> = f
        .inputs
        .iter()
        .map(|i| n.solve(&i.as_input(), &SolveBudget::UNLIMITED).u0)
        .collect();
    assert_eq!(u.len(), 8);
    assert_eq!(reversals(&u), 0, "{u:#?}");
    for w in u.windows(2) {
        for (a, b) in w[0].iter().zip(&w[1]) {
            assert!((b - a).abs() < 0.2, "{u:#?}");
        }
    }
}

#[test]
fn the_sqp_converges_instead_of_cycling() {
    // The same tick with more and more SQP iterations: the KKT value must fall and the first
    // control settle, not alternate between two plans.
    let input = fixture().inputs[0];
    let solve = |iterations: u32| {
        let mut n = nmpc(|c| c.max_sqp_iterations = iterations);
        n.solve(&input.as_input(), &SolveBudget::UNLIMITED)
    };
    let (s5, s6, s30) = (solve(5), solve(6), solve(30));
    // Full steps: KKT 1.6e4 after 5 and after 30 iterations alike, and u0 ω_r/ω_c = −1/0 after
    // an odd number, 0/−1 after an even one.
    assert_eq!(s30.status, SolveStatus::Converged, "{s30:?}");
    assert!(s5.kkt < 2e3, "{s5:?}");
    for j in 0..4 {
        assert!((s5.u0[j] - s6.u0[j]).abs() < 0.2, "{s5:?} {s6:?}");
    }
}
