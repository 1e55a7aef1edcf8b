//! Tracks of compact segments across scans: nearest-neighbour association within a gate, an
//! alpha-beta (constant-velocity) filter per track, and the rule that makes a track "moving".

use super::segments::DiscView;

/// Tracks kept at most: the per-scan cost is bounded by tracks × candidates. Far more than the
/// people near a robot indoors; when full, new segments wait for a slot.
pub(super) const MAX_TRACKS: usize = 16;
/// Candidates considered per scan, the nearest to the laser.
pub(super) const MAX_CANDIDATES: usize = 32;

/// Gate of the association: a candidate farther than this from a track's prediction is not its
/// measurement, m, plus [`GATE_SPEED`] × interval. 0.25 m is a person's radius: the centre
/// estimate wanders by less.
const GATE_BASE: f64 = 0.25;
/// Growth of the gate with the interval, m/s: the change of velocity of a person walking (up to
/// 1.5 m/s) that the prediction does not know of yet.
const GATE_SPEED: f64 = 1.5;
/// Alpha-beta gains. With a centre estimate good to ~1 cm at 10 Hz these give a velocity noise of
/// ~0.03 m/s and follow a change of pace within about 1 s (Kalata's tracking index ≈ 0.3).
const ALPHA: f64 = 0.5;
const BETA: f64 = 0.2;
/// A track unseen for more than this many scans is dropped: 0.3 s at 10 Hz bridges a short
/// occlusion, and a longer coast on a stale velocity would be a guess.
const MAX_MISSES: u32 = 3;
/// A track needs this speed, m/s, to collect evidence of moving: well above the velocity noise of
/// a static object's track (~0.03 m/s with the gains above) and below a slow walk (0.3 m/s).
const MIN_SPEED: f64 = 0.15;
/// A moving track that slows below this stops being moving, m/s (hysteresis: a person pausing
/// stays moving until nearly still).
const STOP_SPEED: f64 = 0.075;
/// A faster track is a wrong association, not a person, m/s.
const MAX_SPEED: f64 = 3.0;
/// Consecutive associations with speed and free-space evidence before a track is moving: 0.5 s
/// at 10 Hz, long enough that a segment flickering at a wall's grazing end cannot pass.
const CONFIRM: u32 = 5;

/// A track's radius is the mean of its segments' radii over the first 1/this sightings, then
/// follows them with this gain: the per-scan radius jumps by half a beam as beams start or stop
/// grazing the disc's edge, and a radius followed closely would put those jumps into the centre,
/// and into the radial velocity with them.
const RADIUS_GAIN: f64 = 0.1;

/// A segment that may be a person, read as a disc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Candidate {
    pub segment: usize,
    pub disc: DiscView,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Track {
    /// Creation order: ties in association break by it, so the result never depends on slots.
    id: u64,
    position: [f64; 2],
    velocity: [f64; 2],
    /// Smoothed radius of the disc, m.
    radius: f64,
    /// Associations so far (1 after creation).
    hits: u32,
    /// Scans in a row without an association.
    misses: u32,
    /// Associations in a row with speed and free-space evidence.
    evidence: u32,
    moving: bool,
    /// The segment of the latest scan it was associated with.
    segment: Option<usize>,
}

impl Track {
    const EMPTY: Track = Track {
        id: 0,
        position: [0.0; 2],
        velocity: [0.0; 2],
        radius: 0.0,
        hits: 0,
        misses: 0,
        evidence: 0,
        moving: false,
        segment: None,
    };

    fn speed(&self) -> f64 {
        self.velocity[0].hypot(self.velocity[1])
    }
}

/// The tracks, in creation order.
#[derive(Debug, Clone)]
pub(super) struct Tracks {
    tracks: [Track; MAX_TRACKS],
    len: usize,
    next_id: u64,
}

impl Tracks {
    pub fn new() -> Self {
        Self {
            tracks: [Track::EMPTY; MAX_TRACKS],
            len: 0,
            next_id: 0,
        }
    }

    /// Drops every track.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// One scan `dt` s after the previous one (> 0 whenever there are tracks): predicts every
    /// track, associates `candidates` (nearest to the laser first) greedily by distance, updates,
    /// drops the lost and starts tracks on the rest. `evidence(segment, position, velocity)` says
    /// whether an associated track's segment stands in space an older scan saw free or left
    /// space the new scan sees free; it is asked only of tracks fast enough to need it.
    pub fn step<E>(&mut self, dt: f64, candidates: &[Candidate], mut evidence: E)
    where
        E: FnMut(usize, [f64; 2], [f64; 2]) -> bool,
    {
        let candidates = &candidates[..candidates.len().min(MAX_CANDIDATES)];
        if !(dt > 0.0 && dt.is_finite()) {
            self.clear();
        }
        // Predict, and collect the pairs within the gate.
        let gate = GATE_BASE + GATE_SPEED * dt;
        let mut predicted = [[0.0; 2]; MAX_TRACKS];
        let mut pairs = [(0.0f64, 0u64, 0usize, 0usize); MAX_TRACKS * MAX_CANDIDATES];
        let mut n_pairs = 0;
        for (t, track) in self.tracks[..self.len].iter_mut().enumerate() {
            track.segment = None;
            predicted[t] = [
                track.position[0] + track.velocity[0] * dt,
                track.position[1] + track.velocity[1] * dt,
            ];
            for (c, cand) in candidates.iter().enumerate() {
                let z = cand.disc.centre(track.radius);
                let d = (z[0] - predicted[t][0]).hypot(z[1] - predicted[t][1]);
                if d <= gate {
                    pairs[n_pairs] = (d, track.id, t, c);
                    n_pairs += 1;
                }
            }
        }
        // Greedy by distance (ties by track age, then candidate): the closest pairs first.
        pairs[..n_pairs]
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.3.cmp(&b.3)));
        let mut track_used = [false; MAX_TRACKS];
        let mut cand_used = [false; MAX_CANDIDATES];
        for &(_, _, t, c) in &pairs[..n_pairs] {
            if track_used[t] || cand_used[c] {
                continue;
            }
            track_used[t] = true;
            cand_used[c] = true;
            let track = &mut self.tracks[t];
            let disc = candidates[c].disc;
            let gain = (1.0 / f64::from(track.hits + 1)).max(RADIUS_GAIN);
            track.radius += gain * (disc.radius - track.radius);
            let z = disc.centre(track.radius);
            if track.hits == 1 {
                // Second sighting: the velocity from two positions, which the filter then refines.
                track.velocity = [
                    (z[0] - track.position[0]) / dt,
                    (z[1] - track.position[1]) / dt,
                ];
                track.position = z;
            } else {
                let p = predicted[t];
                let r = [z[0] - p[0], z[1] - p[1]];
                track.position = [p[0] + ALPHA * r[0], p[1] + ALPHA * r[1]];
                track.velocity = [
                    track.velocity[0] + BETA / dt * r[0],
                    track.velocity[1] + BETA / dt * r[1],
                ];
            }
            track.hits = track.hits.saturating_add(1);
            track.misses = 0;
            track.segment = Some(candidates[c].segment);
            let speed = track.speed();
            if (MIN_SPEED..=MAX_SPEED).contains(&speed)
                && evidence(candidates[c].segment, track.position, track.velocity)
            {
                track.evidence = track.evidence.saturating_add(1);
            } else {
                track.evidence = 0;
            }
            if track.evidence >= CONFIRM {
                track.moving = true;
            }
            if !(STOP_SPEED..=MAX_SPEED).contains(&speed) {
                track.moving = false;
            }
        }
        // Coast the unassociated, then drop the lost ones (keeping the order).
        let mut kept = 0;
        for t in 0..self.len {
            let mut track = self.tracks[t];
            if !track_used[t] {
                track.position = predicted[t];
                track.misses += 1;
                track.evidence = 0;
            }
            if track.misses <= MAX_MISSES {
                self.tracks[kept] = track;
                kept += 1;
            }
        }
        self.len = kept;
        for (c, cand) in candidates.iter().enumerate() {
            if cand_used[c] || self.len == MAX_TRACKS {
                continue;
            }
            self.tracks[self.len] = Track {
                id: self.next_id,
                position: cand.disc.centre(cand.disc.radius),
                radius: cand.disc.radius,
                hits: 1,
                segment: Some(cand.segment),
                ..Track::EMPTY
            };
            self.next_id += 1;
            self.len += 1;
        }
    }

    /// The moving tracks seen in the latest scan: (segment, velocity), oldest track first.
    pub fn moving(&self) -> impl Iterator<Item = (usize, [f64; 2])> + '_ {
        self.tracks[..self.len]
            .iter()
            .filter(|t| t.moving)
            .filter_map(|t| t.segment.map(|s| (s, t.velocity)))
    }

    /// How many tracks are moving (seen in the latest scan or coasting).
    pub fn moving_count(&self) -> usize {
        self.tracks[..self.len].iter().filter(|t| t.moving).count()
    }

    /// How many tracks there are.
    pub fn len(&self) -> usize {
        self.len
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A disc of radius 0.25 m centred at (x, y), seen from the origin.
    fn seen(segment: usize, x: f64, y: f64) -> Candidate {
        let d = x.hypot(y);
        Candidate {
            segment,
            disc: DiscView {
                sensor: [0.0; 2],
                direction: [x / d, y / d],
                near: d - 0.25,
                radius: 0.25,
            },
        }
    }

    fn at(x: f64, y: f64) -> Candidate {
        seen(0, x, y)
    }

    #[test]
    fn tracker_a_steady_walker_with_evidence_becomes_moving_and_its_speed_converges() {
        let mut tracks = Tracks::new();
        let mut asked = 0;
        for k in 0..20 {
            let x = 1.0 + 0.05 * k as f64;
            tracks.step(0.1, &[at(x, 1.0), at(3.0, -1.0)], |_, _, _| {
                asked += 1;
                true
            });
            assert_eq!(
                tracks.moving_count() == 1,
                k >= CONFIRM as usize,
                "scan {k}"
            );
        }
        assert_eq!(tracks.len(), 2);
        let (_, v) = tracks.moving().next().unwrap();
        assert!((v[0] - 0.5).abs() < 1e-9 && v[1].abs() < 1e-9, "{v:?}");
        // The static one is never asked for evidence.
        assert_eq!(asked, 19);
    }

    #[test]
    fn tracker_without_free_space_evidence_nothing_moves_and_lost_tracks_go() {
        let mut tracks = Tracks::new();
        for k in 0..20 {
            tracks.step(0.1, &[at(1.0 + 0.05 * k as f64, 1.0)], |_, _, _| false);
        }
        assert_eq!(tracks.moving_count(), 0);
        for _ in 0..=MAX_MISSES {
            assert_eq!(tracks.len(), 1);
            tracks.step(0.1, &[], |_, _, _| true);
        }
        assert_eq!(tracks.len(), 0);
        // A bad interval drops everything.
        tracks.step(0.1, &[at(1.0, 0.0)], |_, _, _| true);
        tracks.step(f64::NAN, &[], |_, _, _| true);
        assert_eq!(tracks.len(), 0);
    }

    #[test]
    fn tracker_capacity_is_fixed_and_filled_nearest_first() {
        let mut tracks = Tracks::new();
        let many: Vec<Candidate> = (0..40).map(|k| seen(k, 1.0 + k as f64, 0.0)).collect();
        tracks.step(0.1, &many, |_, _, _| true);
        assert_eq!(tracks.len(), MAX_TRACKS);
        assert!(
            tracks.tracks[..MAX_TRACKS]
                .iter()
                .all(|t| t.segment.unwrap() < MAX_TRACKS)
        );
    }
}
