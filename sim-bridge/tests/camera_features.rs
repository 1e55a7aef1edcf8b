//! Camera features: a feature behind a wall is never reported; one in view at 3 m is reported
//! with the configured probability; every reported feature is the first surface along its bearing
//! (walls and movers occlude); sharing lines of sight per face changes nothing.

mod common;

use common::{Driver, noise_free, pose, world_from};
use glam::DVec2;
use model::config::Config;
use model::grid::{Cell, OccupancyGrid};
use model::raycast::{RangeLimits, Ray, UnknownCells};
use model::world::World;
use publishers::Message;
use publishers::msg::camera::CameraFrame;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_bridge::SimNode;
use sim_bridge::cast::Caster;
use sim_bridge::movers::Movers;
use sim_bridge::sensors::camera::CameraModel;
use sim_bridge::texture::{Feature, Texture};

/// A 6 × 4 m room with a thin pillar (x 3.0–3.2, y 0.6–1.4) in front of a thick one
/// (x 3.8–4.3, y 0.2–1.8).
fn pillars() -> OccupancyGrid {
    let mut grid = OccupancyGrid::new(140, 100, 0.05, [-0.5, -0.5], Cell::Unknown).unwrap();
    grid.fill_rect([-0.1, -0.1], [6.1, 4.1], Cell::Occupied);
    grid.fill_rect([0.0, 0.0], [6.0, 4.0], Cell::Free);
    grid.fill_rect([3.0, 0.6], [3.2, 1.4], Cell::Occupied);
    grid.fill_rect([3.8, 0.2], [4.3, 1.8], Cell::Occupied);
    grid
}

fn feature(x: f64, y: f64, normal: DVec2, word: u32, face: u32) -> Feature {
    Feature {
        position: DVec2::new(x, y),
        normal,
        word,
        response: 0.5,
        face,
    }
}

#[test]
fn hidden_features_never_show_and_visible_ones_with_the_configured_probability() {
    let config = noise_free();
    let grid = pillars();
    let world = world_from(grid.clone(), "");
    // The camera at (0.8, 1.625) looks along +x. Word 7 faces it head-on 3 m away on the thick
    // pillar; word 9, on the same face lower down, is behind the thin pillar.
    let camera = pose(0.8, 1.625, 0.0);
    let texture = Texture::from_features(
        &grid,
        vec![
            feature(3.8, 1.625, -DVec2::X, 7, 0),
            feature(3.8, 1.025, -DVec2::X, 9, 1),
        ],
    );
    let mut node = SimNode::new(&config, &world, camera, 5).unwrap();
    node.set_texture(texture);
    let mut d = Driver::new(node);
    let (mut frames, mut seen, mut hidden) = (0u64, 0u64, 0u64);
    while frames < 2000 {
        d.idle(0.001, |tick| {
            if let Some(frame) = tick.camera {
                frames += 1;
                for (word, bearing, depth) in frame.features() {
                    match word {
                        7 => {
                            seen += 1;
                            assert!(bearing.abs() < 1e-3 && (depth - 3.0).abs() < 1e-9);
                        }
                        _ => hidden += 1,
                    }
                }
            }
        });
    }
    assert_eq!(hidden, 0);
    // near_prob up to near_range, then linearly to far_prob at depth_max; head-on, cos = 1.
    let det = &config.sensors.camera.detection;
    let depth_max = config.sensors.camera.depth_max;
    let p = det.near_prob
        + (det.far_prob - det.near_prob) * (3.0 - det.near_range) / (depth_max - det.near_range);
    let n = frames as f64;
    let sigma = (n * p * (1.0 - p)).sqrt();
    assert!(
        (seen as f64 - n * p).abs() < 4.0 * sigma,
        "seen {seen} of {frames}, expected {:.0} ± {:.0}",
        n * p,
        4.0 * sigma
    );
}

#[test]
fn a_mover_hides_what_is_behind_it() {
    let config = noise_free();
    let grid = pillars();
    let world = world_from(
        grid.clone(),
        "  - {radius: 0.2, speed: 1.0, path: [[2.3, 1.625]]}\n",
    );
    let texture = Texture::from_features(&grid, vec![feature(3.8, 1.625, -DVec2::X, 7, 0)]);
    let mut node = SimNode::new(&config, &world, pose(0.8, 1.625, 0.0), 5).unwrap();
    node.set_texture(texture);
    let mut d = Driver::new(node);
    let mut frames = 0;
    d.idle(20.0, |tick| {
        if let Some(frame) = tick.camera {
            frames += 1;
            assert_eq!(frame.feature_count, 0);
        }
    });
    assert_eq!(frames, 300);
}

/// Frames from random free poses of `world` with its texture, by two cameras alike but for
/// sharing their lines of sight.
fn random_frames(
    world: &World,
    config: &Config,
    poses: usize,
    mut check: impl FnMut(&CameraFrame, &CameraFrame, DVec2, f64, &Caster, &Movers),
) {
    let grid = world.grid();
    let caster = Caster::new(grid);
    let movers = Movers::new(&world.movers);
    let texture = Texture::generate(grid, &config.sensors.texture, 4);
    let mut shared = CameraModel::new(&config.sensors.camera, ChaCha8Rng::seed_from_u64(9));
    let mut unshared = CameraModel::new(&config.sensors.camera, ChaCha8Rng::seed_from_u64(9));
    unshared.set_unshared_lines_of_sight(true);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut a: Box<CameraFrame> = bytemuck::zeroed_box();
    let mut b: Box<CameraFrame> = bytemuck::zeroed_box();
    let [ox, oy] = grid.origin();
    let [sx, sy] = grid.size_m();
    let mut done = 0;
    while done < poses {
        let p = DVec2::new(ox + rng.random::<f64>() * sx, oy + rng.random::<f64>() * sy);
        if caster.field().clearance(p) < 0.2 || movers.overlaps_sweep(p, p, 0.22) {
            continue;
        }
        let heading = rng.random::<f64>() * std::f64::consts::TAU;
        shared.frame(&mut a, 0, &caster, &movers, &texture, p, heading);
        unshared.frame(&mut b, 0, &caster, &movers, &texture, p, heading);
        check(&a, &b, p, heading, &caster, &movers);
        done += 1;
    }
}

#[test]
fn every_reported_feature_is_the_first_surface_along_its_bearing() {
    let mut config = noise_free();
    // Bearings to a millionth of a radian, so the bearing's ray meets the feature itself.
    config.sensors.camera.width_px = 10_000_000;
    for name in ["apartment", "bistro_people"] {
        let world = World::load(name).unwrap();
        let grid = world.grid();
        let mut reported = 0;
        random_frames(&world, &config, 400, |frame, _, p, heading, _, movers| {
            assert!(frame.validate().is_ok());
            for (_, bearing, depth) in frame.features() {
                let dir = DVec2::from_angle(heading + bearing);
                let ray = Ray::new([p.x, p.y], [dir.x, dir.y]).unwrap();
                let limits = RangeLimits::new(0.0, 10.0).unwrap();
                let wall = grid
                    .cast(&ray, limits, UnknownCells::Block)
                    .range()
                    .unwrap();
                let mover = movers.ray_hit(p, dir, 10.0).unwrap_or(f64::INFINITY);
                assert!(
                    (wall - depth).abs() < 1e-5 && mover > depth,
                    "{name}: feature at {depth} m, bearing {bearing}, but the first surface is \
                     at {wall} m (mover {mover})"
                );
                reported += 1;
            }
        });
        assert!(reported > 10_000, "{name}: {reported}");
    }
}

#[test]
fn sharing_lines_of_sight_per_face_changes_no_frame() {
    let config = Config::default();
    for name in ["apartment", "bistro_people"] {
        let world = World::load(name).unwrap();
        random_frames(&world, &config, 400, |a, b, _, _, _, _| {
            assert_eq!(a.as_bytes(), b.as_bytes(), "{name}");
        });
    }
}
