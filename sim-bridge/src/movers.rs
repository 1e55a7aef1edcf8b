//! Moving obstacles: discs (people, carts) walking looped paths at constant speed, declared by the
//! world's YAML (`movers`). The lidar and the camera see them; the robot cannot overlap them.
//!
//! A mover yields to the robot: it holds still for a step when its next position would overlap
//! the robot's disc, so the two never overlap whoever moves. Movers pass through each other (a
//! crowd is not the point) and stay clear of walls by construction (their paths are checked when
//! the world is loaded).

use glam::DVec2;
use model::map_io::yaml::MoverSpec;

/// One mover's state.
#[derive(Debug, Clone)]
struct Mover {
    radius: f64,
    speed: f64,
    path: Vec<DVec2>,
    /// Segment being walked: from `path[segment]` to the next point (cyclically).
    segment: usize,
    /// Distance walked along that segment, m.
    along: f64,
    position: DVec2,
}

impl Mover {
    fn new(spec: &MoverSpec) -> Self {
        let path: Vec<DVec2> = spec.path.iter().map(|&[x, y]| DVec2::new(x, y)).collect();
        Self {
            radius: spec.radius,
            speed: spec.speed,
            position: path[0],
            path,
            segment: 0,
            along: 0.0,
        }
    }

    /// Where walking `distance` further would take it: (segment, along, position).
    fn walked(&self, distance: f64) -> (usize, f64, DVec2) {
        let n = self.path.len();
        let (mut segment, mut along, mut left) = (self.segment, self.along, distance);
        // A loop of zero length (or a single point) stands still; bounding the laps keeps a
        // degenerate path from looping for ever.
        for _ in 0..2 * n + 2 {
            let (a, b) = (self.path[segment], self.path[(segment + 1) % n]);
            let length = a.distance(b);
            if along + left <= length {
                along += left;
                let p = if length > 0.0 {
                    a + (b - a) * (along / length)
                } else {
                    a
                };
                return (segment, along, p);
            }
            left -= length - along;
            segment = (segment + 1) % n;
            along = 0.0;
        }
        (self.segment, self.along, self.position)
    }
}

/// Every mover of a world.
#[derive(Debug, Clone, Default)]
pub struct Movers {
    movers: Vec<Mover>,
}

impl Movers {
    pub fn new(specs: &[MoverSpec]) -> Self {
        Self {
            movers: specs
                .iter()
                .filter(|s| !s.path.is_empty())
                .map(Mover::new)
                .collect(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.movers.is_empty()
    }

    pub fn len(&self) -> usize {
        self.movers.len()
    }

    /// Centre and radius of each mover.
    pub fn discs(&self) -> impl Iterator<Item = (DVec2, f64)> + '_ {
        self.movers.iter().map(|m| (m.position, m.radius))
    }

    /// Moves every mover on by `dt` s, except those whose new position would overlap the disc of
    /// `robot_radius` at `robot`; returns how many held still for that reason.
    pub fn advance(&mut self, dt: f64, robot: DVec2, robot_radius: f64) -> u64 {
        let mut held = 0;
        for m in &mut self.movers {
            if m.path.len() < 2 {
                continue;
            }
            let (segment, along, position) = m.walked(m.speed * dt);
            let reach = m.radius + robot_radius;
            if position.distance_squared(robot) < reach * reach {
                held += 1;
                continue;
            }
            m.segment = segment;
            m.along = along;
            m.position = position;
        }
        held
    }

    /// Whether a disc of `radius` whose centre moves from `from` to `to` would overlap a mover.
    pub fn overlaps_sweep(&self, from: DVec2, to: DVec2, radius: f64) -> bool {
        self.movers.iter().any(|m| {
            let reach = m.radius + radius;
            point_segment_distance_squared(m.position, from, to) < reach * reach
        })
    }

    /// Distance along the unit direction `dir` from `origin` to the nearest mover's edge within
    /// `max` m (0 if `origin` is inside one).
    pub fn ray_hit(&self, origin: DVec2, dir: DVec2, max: f64) -> Option<f64> {
        let mut best: Option<f64> = None;
        for m in &self.movers {
            let f = origin - m.position;
            let b = f.dot(dir);
            let c = f.length_squared() - m.radius * m.radius;
            let t = if c <= 0.0 {
                0.0
            } else {
                let disc = b * b - c;
                if b >= 0.0 || disc < 0.0 {
                    continue;
                }
                -b - disc.sqrt()
            };
            if t <= max && best.is_none_or(|x| t < x) {
                best = Some(t);
            }
        }
        best
    }

    /// Whether a mover's disc comes strictly between `from` and `to` (a line of sight).
    pub fn blocks_segment(&self, from: DVec2, to: DVec2) -> bool {
        self.movers
            .iter()
            .any(|m| point_segment_distance_squared(m.position, from, to) < m.radius * m.radius)
    }
}

/// Squared distance from `q` to the segment `a`–`b`.
pub(crate) fn point_segment_distance_squared(q: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((q - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t).distance_squared(q)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(path: &[[f64; 2]]) -> MoverSpec {
        MoverSpec {
            radius: 0.25,
            speed: 1.0,
            path: path.to_vec(),
        }
    }

    #[test]
    fn a_mover_walks_its_loop_at_its_speed() {
        let mut movers = Movers::new(&[spec(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]])]);
        let far = DVec2::new(100.0, 100.0);
        for _ in 0..2500 {
            movers.advance(1e-3, far, 0.2);
        }
        let (p, _) = movers.discs().next().unwrap();
        assert!(p.distance(DVec2::new(2.0, 0.5)) < 1e-9, "{p}");
        // The loop is 2 + 1 + √5 m long; one lap brings it back to the start.
        let lap = 3.0 + 5f64.sqrt();
        let steps = ((lap - 2.5) / 1e-3).round() as usize;
        for _ in 0..steps {
            movers.advance(1e-3, far, 0.2);
        }
        let (p, _) = movers.discs().next().unwrap();
        assert!(p.distance(DVec2::ZERO) < 2e-3, "{p}");
    }

    #[test]
    fn a_mover_yields_to_the_robot() {
        let mut movers = Movers::new(&[spec(&[[0.0, 0.0], [2.0, 0.0]])]);
        let robot = DVec2::new(1.0, 0.0);
        let mut held = 0;
        for _ in 0..3000 {
            held += movers.advance(1e-3, robot, 0.22);
            let (p, r) = movers.discs().next().unwrap();
            assert!(p.distance(robot) >= r + 0.22 - 1e-12);
        }
        assert!(held > 2000, "{held}");
    }

    #[test]
    fn rays_and_sight_lines_meet_the_disc() {
        let movers = Movers::new(&[spec(&[[2.0, 0.0]])]);
        let hit = movers.ray_hit(DVec2::ZERO, DVec2::X, 10.0).unwrap();
        assert!((hit - 1.75).abs() < 1e-12);
        assert_eq!(movers.ray_hit(DVec2::ZERO, DVec2::X, 1.0), None);
        assert_eq!(movers.ray_hit(DVec2::ZERO, -DVec2::X, 10.0), None);
        assert_eq!(
            movers.ray_hit(DVec2::new(2.1, 0.0), DVec2::Y, 10.0),
            Some(0.0)
        );
        assert!(movers.blocks_segment(DVec2::ZERO, DVec2::new(4.0, 0.2)));
        assert!(!movers.blocks_segment(DVec2::ZERO, DVec2::new(1.5, 0.0)));
        assert!(movers.overlaps_sweep(DVec2::ZERO, DVec2::new(1.6, 0.0), 0.2));
        assert!(!movers.overlaps_sweep(DVec2::ZERO, DVec2::new(1.5, 0.0), 0.2));
    }
}
