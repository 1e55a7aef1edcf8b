//! The `live` benchmark: does a Foxglove client watching the run reach rt-core? The `e2e` run
//! ([`crate::e2e`], route mode, real time) twice in one bench, first without the live view, then
//! with `swivel run --foxglove` and a client subscribed to every channel
//! ([`crate::foxglove_client`]); rt-core's wake-up and tick percentiles of both, side by side,
//! with their ratios (with ÷ without). The view is a thread of the supervisor on its own
//! iceoryx2 subscriptions, so the ratios should be within the machine's noise.

use serde::Serialize;
use serde_json::Value;

use crate::e2e::{self, E2eOptions, E2eSection};
use crate::histogram::HgrmSet;

/// The `live` section of `bench.json`.
#[derive(Debug, Clone, Serialize)]
pub struct LiveSection {
    pub without_client: E2eSection,
    pub with_client: E2eSection,
    /// rt-core's p99 with the client ÷ without it.
    pub wake_p99_ratio: Option<f64>,
    pub tick_p99_ratio: Option<f64>,
}

fn p99_ratio(with: &Value, without: &Value) -> Option<f64> {
    let (a, b) = (with["p99_us"].as_f64()?, without["p99_us"].as_f64()?);
    (b > 0.0).then(|| a / b)
}

/// Runs `base` without and then with a client.
pub fn run(base: &E2eOptions, hgrm: &mut HgrmSet) -> Result<LiveSection, String> {
    let without_client = e2e::run(
        &E2eOptions {
            foxglove_client: false,
            hgrm_prefix: "live-without-",
            run_dir: base.run_dir.join("without-client"),
            ..base.clone()
        },
        hgrm,
    )?;
    let with_client = e2e::run(
        &E2eOptions {
            foxglove_client: true,
            hgrm_prefix: "live-with-",
            run_dir: base.run_dir.join("with-client"),
            ..base.clone()
        },
        hgrm,
    )?;
    if with_client
        .foxglove_client
        .as_ref()
        .is_none_or(|c| c.messages.is_empty())
    {
        return Err("the Foxglove client received nothing".to_owned());
    }
    Ok(LiveSection {
        wake_p99_ratio: p99_ratio(&with_client.rt_core.wake, &without_client.rt_core.wake),
        tick_p99_ratio: p99_ratio(&with_client.rt_core.tick, &without_client.rt_core.tick),
        without_client,
        with_client,
    })
}
