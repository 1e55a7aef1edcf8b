//! `swivel check PATH...`: validate configuration files and worlds without running anything.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use model::config::{Config, ConfigSources, Scenario};
use model::world::{World, WorldError};

use super::{EXIT_BAD_INPUT, say};

/// Validate configuration files and worlds
///
/// What each argument is, by its name:
///
/// - A path ending in .yaml or .yml is a world: a ROS map_server map (YAML + PGM), with swivel's
///   optional `start: [x, y, yaw]`. A shipped world's name (apartment, bistro) checks the world
///   compiled into swivel. For a world, the line reports its size, resolution, free, occupied and
///   unknown area (m² and cells) and whether the start pose is free.
///
/// - Anything else is a configuration file: a section file (robot.toml, sensors.toml,
///   estimation.toml, nmpc.toml, planner.toml, rt.toml) replaces that section of the compiled-in
///   defaults; a scenario file (with a `name` key, or in a scenarios/ directory) is applied over
///   them.
///
/// Prints `ok PATH…` per valid argument on stderr; the first invalid one is reported in one line
/// (`FILE:LINE:COLUMN: FIELD PROBLEM` where a position is known) and exits with status 2.
#[derive(clap::Args)]
pub struct Args {
    /// Files (or shipped world names) to validate, in order; the first invalid one stops the check.
    #[arg(required = true, value_name = "PATH")]
    paths: Vec<PathBuf>,
}

/// Prints `ok <path>…` per valid argument on stderr; the first error is printed as one line and
/// exits with status 2.
pub fn run(args: &Args) -> ExitCode {
    for path in &args.paths {
        let checked = match Kind::of(path) {
            Kind::World(name) => check_world(path, name).map_err(|e| e.to_string()),
            Kind::Config => check_config(path).map_err(|e| e.to_string()),
        };
        match checked {
            Ok(line) => say(&line),
            Err(error) => {
                say(&error);
                return ExitCode::from(EXIT_BAD_INPUT);
            }
        }
    }
    ExitCode::SUCCESS
}

/// What an argument names.
enum Kind<'a> {
    /// A shipped world (by name), a map YAML (by extension), or a bare name that is no file
    /// (which can only have meant a world).
    World(Option<&'a str>),
    Config,
}

impl<'a> Kind<'a> {
    fn of(path: &'a Path) -> Self {
        let yaml = path.extension().is_some_and(|e| e == "yaml" || e == "yml");
        match path.to_str() {
            Some(name) if World::is_shipped(name) => Self::World(Some(name)),
            _ if yaml => Self::World(None),
            // No extension and no such file: a world's name, perhaps misspelt.
            Some(name) if path.extension().is_none() && !path.exists() => Self::World(Some(name)),
            _ => Self::Config,
        }
    }
}

fn check_config(path: &Path) -> Result<String, model::config::ConfigError> {
    ConfigSources::for_file(path).and_then(|sources| Config::load(&sources))?;
    Ok(format!("ok {}", path.display()))
}

/// Loads a world (by `name` if given, else from the YAML at `path`) and describes it in one line.
fn check_world(path: &Path, name: Option<&str>) -> Result<String, WorldError> {
    let world = match name {
        Some(name) => World::load(name)?,
        None => World::load_path(path)?,
    };
    let g = world.grid();
    let counts = g.counts();
    let [free, occupied, unknown] = g.areas_m2();
    let [sx, sy] = g.size_m();
    let start = match world.start {
        Some(pose) => {
            // The robot section is the same in every scenario.
            let radius = Config::default_for(Scenario::Hh).robot.footprint_radius;
            world.check_start_disc(pose, radius)?;
            format!("start {pose} free for the robot's {radius} m disc")
        }
        None => "no start pose (pass --start X,Y,YAW)".to_owned(),
    };
    Ok(format!(
        "ok {}: {}×{} cells at {} m ({sx:.2}×{sy:.2} m); free {free:.1} m² ({} cells), \
         occupied {occupied:.1} m² ({} cells), unknown {unknown:.1} m² ({} cells); {start}",
        path.display(),
        g.width(),
        g.height(),
        g.resolution(),
        counts.free,
        counts.occupied,
        counts.unknown,
    ))
}
