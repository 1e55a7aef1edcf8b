//! The closed-loop test course: a rectangular route lined with posts on both sides, so the NMPC
//! always has its 10 obstacles active, and a point of interest the feature headings look at, so the
//! camera heading differs from the direction of travel.

use publishers::Header;
use publishers::msg::plan::{
    Headings, MAX_OBSTACLES, Obstacle, Obstacles, PLAN_MAX_WAYPOINTS, Plan, Waypoint,
};

/// Posts lining a rectangular loop, and the route around it.
#[derive(Debug, Clone)]
pub struct Course {
    /// Corners of the route, counter-clockwise, m.
    corners: [[f64; 2]; 4],
    /// Every post, m.
    posts: Vec<[f64; 2]>,
    /// What the camera's features point at, m.
    point_of_interest: [f64; 2],
    /// Obstacles farther than this are not reported (the reference's 6 × 6 m local costmap), m.
    sensing_range: f64,
}

impl Course {
    /// A `length` × `width` m loop starting at the origin heading +x, posts every `spacing` m on
    /// rectangles `clearance` m inside and outside the route.
    pub fn rectangle(length: f64, width: f64, clearance: f64, spacing: f64) -> Self {
        let corners = [[0.0, 0.0], [length, 0.0], [length, width], [0.0, width]];
        let mut posts = Vec::new();
        for offset in [-clearance, clearance] {
            let (x0, y0) = (-offset, -offset);
            let (x1, y1) = (length + offset, width + offset);
            if x1 <= x0 || y1 <= y0 {
                continue;
            }
            let ring = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
            for k in 0..4 {
                let (a, b) = (ring[k], ring[(k + 1) % 4]);
                let len = (b[0] - a[0]).hypot(b[1] - a[1]);
                let n = (len / spacing).floor() as usize;
                for i in 0..n {
                    let s = i as f64 / n as f64;
                    posts.push([a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])]);
                }
            }
        }
        Self {
            corners,
            posts,
            point_of_interest: [0.5 * length, 0.5 * width],
            sensing_range: 3.0,
        }
    }

    /// The default course of the timing harness: a 6 × 4 m loop, posts 0.6 m either side every
    /// 0.4 m (100 posts), so that 10 are within sensing range nearly everywhere.
    pub fn standard() -> Self {
        Self::rectangle(6.0, 4.0, 0.6, 0.4)
    }

    pub fn posts(&self) -> &[[f64; 2]] {
        &self.posts
    }

    /// Start pose on the route: the first corner, facing along the first side.
    pub fn start_pose(&self) -> [f64; 3] {
        let [a, b] = [self.corners[0], self.corners[1]];
        [a[0], a[1], (b[1] - a[1]).atan2(b[0] - a[0])]
    }

    /// `laps` laps of the route with a waypoint every `step` m (pass-through, heading along the
    /// side), ending at the start with its heading demanded.
    pub fn plan(&self, plan_id: u64, laps: usize, step: f64) -> Plan {
        let mut p: Plan = bytemuck::Zeroable::zeroed();
        p.plan_id = plan_id;
        let mut n = 0;
        'laps: for _ in 0..laps {
            for k in 0..4 {
                let (a, b) = (self.corners[k], self.corners[(k + 1) % 4]);
                let len = (b[0] - a[0]).hypot(b[1] - a[1]);
                let heading = (b[1] - a[1]).atan2(b[0] - a[0]);
                let m = (len / step).round().max(1.0) as usize;
                for i in 1..=m {
                    if n == PLAN_MAX_WAYPOINTS {
                        break 'laps;
                    }
                    let s = i as f64 / m as f64;
                    p.waypoints[n] = Waypoint {
                        position: [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])],
                        heading,
                        must_reach_heading: 0,
                        reserved: 0,
                    };
                    n += 1;
                }
            }
        }
        if n > 0 {
            p.waypoints[n - 1].must_reach_heading = 1;
        }
        p.count = n as u32;
        p
    }

    /// The up to 10 posts nearest `robot_xy` within the sensing range, nearest first.
    pub fn obstacles(&self, header: Header, robot_xy: [f64; 2]) -> Obstacles {
        let mut m: Obstacles = bytemuck::Zeroable::zeroed();
        m.header = header;
        let mut dist = [f64::INFINITY; MAX_OBSTACLES];
        let mut n = 0usize;
        for p in &self.posts {
            let d = (p[0] - robot_xy[0]).hypot(p[1] - robot_xy[1]);
            if d > self.sensing_range || (n == MAX_OBSTACLES && d >= dist[n - 1]) {
                continue;
            }
            let mut i = n.min(MAX_OBSTACLES - 1);
            while i > 0 && dist[i - 1] > d {
                dist[i] = dist[i - 1];
                m.obstacles[i] = m.obstacles[i - 1];
                i -= 1;
            }
            dist[i] = d;
            m.obstacles[i] = Obstacle {
                position: *p,
                velocity: [0.0; 2],
                tracked: 0,
                reserved: 0,
            };
            n = (n + 1).min(MAX_OBSTACLES);
        }
        m.count = n as u32;
        m
    }

    /// The feature heading from `robot_xy`: towards the point of interest.
    pub fn headings(&self, header: Header, robot_xy: [f64; 2]) -> Headings {
        let mut h: Headings = bytemuck::Zeroable::zeroed();
        h.header = header;
        let to = (self.point_of_interest[1] - robot_xy[1])
            .atan2(self.point_of_interest[0] - robot_xy[0]);
        h.headings[0] = to;
        h.scores[0] = 10.0;
        h.count = 1;
        h
    }
}
