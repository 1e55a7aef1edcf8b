//! The world's visual texture: features seeded on every surface between an occupied and a free
//! cell (walls and furniture), each with a visual word, in a bucket grid for lookup by area.
//!
//! The world is cut into square regions (`texture.region_size`). Each region draws, from the seed,
//! a density factor (nearly bare with probability `bare_fraction`, else log-uniform in
//! [`min_factor`, 1]) and a palette of `palette_words` distinct words, drawn without replacement
//! by a Zipf law over the vocabulary, so common words recur from region to region and different
//! places can look alike. Each cell face between an occupied and a free cell then holds a Poisson
//! number of features (mean `density` × face length × its region's factor), at uniform positions
//! along the face away from its corners, each with a word from its region's palette and a
//! response (keypoint strength) that decides which ones a crowded frame keeps.
//!
//! Everything is a function of the grid, the texture configuration and the seed.

use glam::DVec2;
use model::config::sensors::Texture as TextureConfig;
use model::grid::{Cell, CellIndex, OccupancyGrid};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Poisson};

use crate::rng::{self, Stream};

/// Side of a lookup bucket, m.
const BUCKET_SIZE: f64 = 1.0;
/// Features keep this fraction of a face's length clear at each end, so the line of sight to one
/// never runs through the corner of a neighbouring cell.
const FACE_MARGIN: f64 = 0.05;

/// One feature on a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feature {
    /// Position on the face, m.
    pub position: DVec2,
    /// Unit normal of the face, pointing into free space.
    pub normal: DVec2,
    /// Visual word.
    pub word: u32,
    /// Keypoint strength in [0, 1): a frame with more features than it can carry keeps the
    /// strongest.
    pub response: f32,
    /// Which cell face it lies on (faces are numbered in generation order); the features of one
    /// face are adjacent in the texture.
    pub face: u32,
}

/// The features of a world, bucketed by position and, within a bucket, by the way they face.
#[derive(Debug, Clone)]
pub struct Texture {
    /// Sorted by slot (bucket row-major, then facing +x, −x, +y, −y), in generation order within a
    /// slot.
    features: Vec<Feature>,
    /// `features[starts[s]..starts[s + 1]]` is slot s = 4·bucket + facing.
    starts: Vec<u32>,
    buckets: [usize; 2],
    origin: DVec2,
    /// Every normal is ±x or ±y (generated textures are), so a slot's features all face one way.
    axis_aligned: bool,
}

/// The slot, among a bucket's four, of features with `normal`: +x, −x, +y, −y by its larger
/// component.
fn facing(normal: DVec2) -> usize {
    if normal.x.abs() >= normal.y.abs() {
        usize::from(normal.x < 0.0)
    } else {
        2 + usize::from(normal.y < 0.0)
    }
}

impl Texture {
    /// The texture of `grid` for `config` and `seed`.
    pub fn generate(grid: &OccupancyGrid, config: &TextureConfig, seed: u64) -> Self {
        let mut rng = rng::stream(seed, Stream::Texture);
        let [ox, oy] = grid.origin();
        let origin = DVec2::new(ox, oy);
        let [sx, sy] = grid.size_m();
        let regions = Regions::draw(&mut rng, config, [sx, sy]);
        let res = grid.resolution();

        let mut features = Vec::new();
        let mut face = 0u32;
        let (w, h) = (grid.width(), grid.height());
        for y in 0..h {
            for x in 0..w {
                if grid.get(CellIndex::new(x, y)) != Some(Cell::Occupied) {
                    continue;
                }
                let lo = origin + DVec2::new(x as f64, y as f64) * res;
                // The four faces in a fixed order: +x, −x, +y, −y.
                let faces = [
                    (x + 1 < w, x + 1, y, DVec2::X),
                    (x > 0, x.wrapping_sub(1), y, -DVec2::X),
                    (y + 1 < h, x, y + 1, DVec2::Y),
                    (y > 0, x, y.wrapping_sub(1), -DVec2::Y),
                ];
                for (inside, nx, ny, normal) in faces {
                    if !inside || grid.get(CellIndex::new(nx, ny)) != Some(Cell::Free) {
                        continue;
                    }
                    // The face from `start` along `along`, one cell long.
                    let (start, along) = if normal.x != 0.0 {
                        let fx = if normal.x > 0.0 { lo.x + res } else { lo.x };
                        (DVec2::new(fx, lo.y), DVec2::Y)
                    } else {
                        let fy = if normal.y > 0.0 { lo.y + res } else { lo.y };
                        (DVec2::new(lo.x, fy), DVec2::X)
                    };
                    let middle = start + along * (0.5 * res) - origin;
                    let region = regions.of(middle);
                    let mean = config.density * res * region.factor;
                    let count = poisson(&mut rng, mean);
                    for _ in 0..count {
                        let u = FACE_MARGIN + (1.0 - 2.0 * FACE_MARGIN) * rng::uniform(&mut rng);
                        let word = region.palette[rng.random_range(0..region.palette.len())];
                        features.push(Feature {
                            position: start + along * (u * res),
                            normal,
                            word,
                            response: rng.random::<f32>(),
                            face,
                        });
                    }
                    face += 1;
                }
            }
        }
        Self::bucketed(features, origin, [sx, sy])
    }

    /// A texture of the given features over the map of `grid` (for tests and tools that need known
    /// features). Features sharing a `face` id must lie on one cell face, away from its corners,
    /// and be given one after the other: the camera shares their lines of sight.
    pub fn from_features(grid: &OccupancyGrid, features: Vec<Feature>) -> Self {
        let [ox, oy] = grid.origin();
        Self::bucketed(features, DVec2::new(ox, oy), grid.size_m())
    }

    /// `features` sorted into slots over the rectangle from `origin` of `size` m, keeping their
    /// order within a slot. A face lies within one bucket (buckets are whole cells and a face's
    /// features keep off its corners) and faces one way, so its features stay adjacent.
    fn bucketed(features: Vec<Feature>, origin: DVec2, size: [f64; 2]) -> Self {
        let buckets = [
            ((size[0] / BUCKET_SIZE).ceil() as usize).max(1),
            ((size[1] / BUCKET_SIZE).ceil() as usize).max(1),
        ];
        let slot_of = |f: &Feature| -> usize {
            let u = (f.position - origin) / BUCKET_SIZE;
            let bx = (u.x.max(0.0) as usize).min(buckets[0] - 1);
            let by = (u.y.max(0.0) as usize).min(buckets[1] - 1);
            4 * (by * buckets[0] + bx) + facing(f.normal)
        };
        let axis_aligned = features
            .iter()
            .all(|f| f.normal.x == 0.0 || f.normal.y == 0.0);
        let n = 4 * buckets[0] * buckets[1];
        let mut counts = vec![0u32; n + 1];
        for f in &features {
            counts[slot_of(f) + 1] += 1;
        }
        for b in 0..n {
            counts[b + 1] += counts[b];
        }
        let starts = counts.clone();
        let mut next = counts;
        let mut sorted = vec![
            Feature {
                position: DVec2::ZERO,
                normal: DVec2::X,
                word: 0,
                response: 0.0,
                face: 0,
            };
            features.len()
        ];
        for f in features {
            let b = slot_of(&f);
            sorted[next[b] as usize] = f;
            next[b] += 1;
        }
        Self {
            features: sorted,
            starts,
            buckets,
            origin,
            axis_aligned,
        }
    }

    /// Every feature.
    pub fn features(&self) -> &[Feature] {
        &self.features
    }

    /// The features of every bucket that meets the box `lo`–`hi` (a superset of those in the box),
    /// bucket row by bucket row, for `visit`.
    pub fn for_each_near<F: FnMut(&Feature)>(&self, lo: DVec2, hi: DVec2, visit: F) {
        self.for_each_in_buckets(lo, hi, |_, _| true, None, visit);
    }

    /// As [`for_each_near`](Self::for_each_near), skipping the buckets for which `keep` (given
    /// the bucket's lower-left and upper-right corners) says no and, given a `viewer`, the
    /// features of a bucket that certainly face away from it (their normal · (viewer − feature)
    /// ≤ 0). Buckets in row order, within a bucket the features facing +x, −x, +y, −y.
    pub fn for_each_in_buckets<K, F>(
        &self,
        lo: DVec2,
        hi: DVec2,
        keep: K,
        viewer: Option<DVec2>,
        mut visit: F,
    ) where
        K: Fn(DVec2, DVec2) -> bool,
        F: FnMut(&Feature),
    {
        let (Some((x0, x1)), Some((y0, y1))) = (
            self.span(lo.x, hi.x, self.origin.x, self.buckets[0]),
            self.span(lo.y, hi.y, self.origin.y, self.buckets[1]),
        ) else {
            return;
        };
        let viewer = viewer.filter(|_| self.axis_aligned);
        for by in y0..=y1 {
            let row = by * self.buckets[0];
            for bx in x0..=x1 {
                let lo = self.origin + DVec2::new(bx as f64, by as f64) * BUCKET_SIZE;
                let hi = lo + DVec2::splat(BUCKET_SIZE);
                if !keep(lo, hi) {
                    continue;
                }
                // A feature at x in [lo.x, hi.x) facing +x faces a viewer only if viewer.x > x.
                let faces_viewer = |slot: usize| match viewer {
                    None => true,
                    Some(v) => match slot {
                        0 => v.x > lo.x,
                        1 => v.x < hi.x,
                        2 => v.y > lo.y,
                        _ => v.y < hi.y,
                    },
                };
                let bucket = 4 * (row + bx);
                for slot in 0..4 {
                    if !faces_viewer(slot) {
                        continue;
                    }
                    let (from, to) = (self.starts[bucket + slot], self.starts[bucket + slot + 1]);
                    for f in &self.features[from as usize..to as usize] {
                        visit(f);
                    }
                }
            }
        }
    }

    /// The bucket indices `lo`..`hi` covers along one axis, if any.
    fn span(&self, lo: f64, hi: f64, origin: f64, n: usize) -> Option<(usize, usize)> {
        let (a, b) = ((lo - origin) / BUCKET_SIZE, (hi - origin) / BUCKET_SIZE);
        if !(b >= 0.0 && a < n as f64) {
            return None;
        }
        Some(((a.max(0.0)) as usize, (b as usize).min(n - 1)))
    }
}

/// A region's draw: its density factor and its palette of words.
#[derive(Debug, Clone)]
struct Region {
    factor: f64,
    palette: Vec<u32>,
}

/// The regions over the map, row-major from the map's lower-left corner.
struct Regions {
    size: f64,
    columns: usize,
    rows: usize,
    regions: Vec<Region>,
}

impl Regions {
    fn draw(rng: &mut ChaCha8Rng, config: &TextureConfig, map_size: [f64; 2]) -> Self {
        let size = config.region_size;
        let columns = ((map_size[0] / size).ceil() as usize).max(1);
        let rows = ((map_size[1] / size).ceil() as usize).max(1);
        let vocabulary = config.vocabulary as usize;
        // Zipf weights: word w (0 the commonest) has weight 1 / (w + 1)^s.
        let weights: Vec<f64> = (0..vocabulary)
            .map(|w| ((w + 1) as f64).powf(-config.zipf_exponent))
            .collect();
        let palette_words = (config.palette_words as usize).min(vocabulary);
        let mut keys: Vec<(f64, u32)> = Vec::with_capacity(vocabulary);
        let regions = (0..columns * rows)
            .map(|_| {
                let factor = if rng::uniform(rng) < config.bare_fraction {
                    config.bare_factor
                } else {
                    config.min_factor.powf(rng::uniform(rng))
                };
                // Weighted sampling without replacement (Efraimidis–Spirakis): the words with the
                // largest ln(u) / weight.
                keys.clear();
                for (w, weight) in weights.iter().enumerate() {
                    let u = 1.0 - rng::uniform(rng); // in (0, 1]
                    keys.push((u.ln() / weight, w as u32));
                }
                keys.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
                let palette = keys[..palette_words].iter().map(|&(_, w)| w).collect();
                Region { factor, palette }
            })
            .collect();
        Self {
            size,
            columns,
            rows,
            regions,
        }
    }

    /// The region holding `offset` (m from the map's lower-left corner).
    fn of(&self, offset: DVec2) -> &Region {
        let cx = ((offset.x / self.size).max(0.0) as usize).min(self.columns - 1);
        let cy = ((offset.y / self.size).max(0.0) as usize).min(self.rows - 1);
        &self.regions[cy * self.columns + cx]
    }
}

/// A Poisson draw with mean `mean` (0 for a mean of 0).
fn poisson(rng: &mut ChaCha8Rng, mean: f64) -> u64 {
    if mean <= 0.0 {
        return 0;
    }
    match Poisson::new(mean) {
        Ok(p) => p.sample(rng) as u64,
        Err(_) => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::config::Config;
    use model::world::World;

    #[test]
    fn texture_is_a_function_of_world_and_seed() {
        let world = World::load("apartment").unwrap();
        let config = Config::default().sensors.texture;
        let a = Texture::generate(world.grid(), &config, 7);
        let b = Texture::generate(world.grid(), &config, 7);
        let c = Texture::generate(world.grid(), &config, 8);
        assert_eq!(a.features(), b.features());
        assert_ne!(a.features(), c.features());
        assert!(a.features().len() > 10_000, "{}", a.features().len());
    }

    #[test]
    fn features_lie_on_faces_between_occupied_and_free_cells() {
        let world = World::load("apartment").unwrap();
        let grid = world.grid();
        let config = Config::default().sensors.texture;
        let texture = Texture::generate(grid, &config, 1);
        for f in texture.features() {
            let p = [f.position.x, f.position.y];
            let inside = [p[0] - f.normal.x * 0.01, p[1] - f.normal.y * 0.01];
            let outside = [p[0] + f.normal.x * 0.01, p[1] + f.normal.y * 0.01];
            assert_eq!(grid.cell_at(inside), Cell::Occupied, "{f:?}");
            assert_eq!(grid.cell_at(outside), Cell::Free, "{f:?}");
            assert!(f.word < config.vocabulary);
        }
    }

    #[test]
    fn density_varies_by_region_and_common_words_recur() {
        let world = World::load("apartment").unwrap();
        let config = Config::default().sensors.texture;
        let texture = Texture::generate(world.grid(), &config, 3);
        // Features per 2 m region: some regions are nearly bare, others dense.
        let mut per_region = vec![0usize; 9 * 7];
        let mut words = vec![0usize; config.vocabulary as usize];
        for f in texture.features() {
            let u = (f.position - texture.origin) / config.region_size;
            per_region[(u.y as usize).min(6) * 9 + (u.x as usize).min(8)] += 1;
            words[f.word as usize] += 1;
        }
        let busy = per_region.iter().copied().max().unwrap();
        let sparse = per_region
            .iter()
            .filter(|&&n| n > 0 && n * 10 < busy)
            .count();
        assert!(sparse >= 3, "{per_region:?}");
        // Zipf: the commonest word is far more frequent than a typical one.
        let mut sorted = words.clone();
        sorted.sort_unstable();
        assert!(sorted[sorted.len() - 1] > 10 * sorted[sorted.len() / 2].max(1));
    }

    #[test]
    fn buckets_find_every_feature_in_a_box() {
        let world = World::load("apartment").unwrap();
        let config = Config::default().sensors.texture;
        let texture = Texture::generate(world.grid(), &config, 5);
        let (lo, hi) = (DVec2::new(2.3, 1.1), DVec2::new(5.7, 4.2));
        let mut near = Vec::new();
        texture.for_each_near(lo, hi, |f| near.push(*f));
        let inside = |f: &Feature| f.position.cmpge(lo).all() && f.position.cmple(hi).all();
        let want: Vec<Feature> = texture
            .features()
            .iter()
            .filter(|f| inside(f))
            .copied()
            .collect();
        let got: Vec<Feature> = near.into_iter().filter(inside).collect();
        assert!(!want.is_empty());
        assert_eq!(got.len(), want.len());
    }
}
