//! What a run simulates, as the `explore` and `run` commands take it: world, start pose, scenario,
//! configuration files, seed, duration and (route mode) the route, resolved into checked values.

use std::path::PathBuf;

use model::config::{Config, ConfigFileKind, ConfigSources, Scenario, ScenarioSource};
use model::world::{StartPose, World, parse_start};
use planner::route::Route;

/// The options every simulated run takes.
#[derive(clap::Args, Debug, Clone)]
pub struct SceneArgs {
    /// A shipped world (apartment, bistro, bistro_people) or a map_server YAML file
    #[arg(long, value_name = "NAME|PATH.yaml", default_value = model::world::DEFAULT_WORLD)]
    pub world: String,
    /// Start pose X,Y,YAW (m, m, rad); default: the world's `start`
    #[arg(long, value_name = "X,Y,YAW", allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Scenario of the paper's Table I: a, a_nc, hh, hh_nc, oc, oc_nc, y0, y0_nc
    #[arg(long, value_name = "NAME", default_value = "hh")]
    pub scenario: String,
    /// Section files (robot.toml … rt.toml) replacing that section, or one scenario file
    #[arg(long = "config", value_name = "FILE")]
    pub configs: Vec<PathBuf>,
    /// Seed of the simulator's noise
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Simulated seconds to run
    #[arg(
        long,
        value_name = "S",
        default_value_t = 600.0,
        allow_negative_numbers = true
    )]
    pub duration: f64,
    /// Route file (TOML waypoints with headings) to follow instead of exploring (route mode;
    /// shipped: configs/routes/)
    #[arg(long, value_name = "FILE")]
    pub route: Option<PathBuf>,
}

/// A checked scene.
pub struct Scene {
    pub config: Config,
    pub world: World,
    pub start: StartPose,
    pub seed: u64,
    pub duration_s: f64,
    /// The route to follow (route mode), or `None` to explore.
    pub route: Option<SceneRoute>,
}

/// A route given with `--route`.
#[derive(Debug, Clone)]
pub struct SceneRoute {
    pub route: Route,
    /// The file it came from.
    pub source: String,
    /// The file's text, to copy into the run directory.
    pub text: String,
}

impl SceneArgs {
    /// Loads and checks everything; the error is one line naming what is wrong.
    pub fn resolve(&self) -> Result<Scene, String> {
        if !(self.duration.is_finite() && self.duration > 0.0 && self.duration <= 1e7) {
            return Err(format!(
                "--duration expects seconds in (0, 1e7], got {}",
                self.duration
            ));
        }
        let config = load_config(&self.configs, &self.scenario)?;
        let world = World::load(&self.world).map_err(|e| e.to_string())?;
        let start = match &self.start {
            Some(s) => Some(parse_start(s).map_err(|e| format!("--start: {e}"))?),
            None => None,
        };
        let start = world.start_pose(start).map_err(|e| e.to_string())?;
        world
            .check_start_disc(start, config.robot.footprint_radius)
            .map_err(|e| e.to_string())?;
        let route = match &self.route {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .map_err(|e| format!("{}: cannot read the route: {e}", path.display()))?;
                let source = path.display().to_string();
                let route = Route::parse(&source, &text).map_err(|e| e.to_string())?;
                Some(SceneRoute {
                    route,
                    source,
                    text,
                })
            }
            None => None,
        };
        Ok(Scene {
            config,
            world,
            start,
            seed: self.seed,
            duration_s: self.duration,
            route,
        })
    }
}

/// The configuration of `--config` files over the scenario `scenario` (a scenario file among the
/// `--config` files wins over the name).
pub(super) fn load_config(configs: &[PathBuf], scenario: &str) -> Result<Config, String> {
    let mut sources = ConfigSources::default();
    for path in configs {
        sources = match ConfigFileKind::of(path).map_err(|e| e.to_string())? {
            ConfigFileKind::Section(section) => sources.with_section_file(section, path),
            ConfigFileKind::Scenario => sources.with_scenario(ScenarioSource::File(path.clone())),
        };
    }
    let named =
        Scenario::from_name(scenario).ok_or_else(|| format!("unknown scenario {scenario:?}"))?;
    if !matches!(sources.scenario, Some(ScenarioSource::File(_))) {
        sources = sources.with_scenario(ScenarioSource::Named(named));
    }
    Config::load(&sources).map_err(|e| e.to_string())
}
