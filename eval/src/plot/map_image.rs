//! `map.png`: the estimated occupancy grid as a picture, with the ground-truth path, the SLAM
//! estimate and the accepted loop closures drawn over it.
//!
//! Orientation: world +x is right and world +y is up, so the image's row 0 is the grid's top row
//! (largest y). The grid stores row 0 at the bottom (`model::grid`), hence the flip in
//! [`to_pixel`]. Cell colours are map_server's (free 254, occupied 0, unknown 205), so the picture
//! reads like any ROS map.
//!
//! Lines are rasterised here (Bresenham with a square brush) rather than by a drawing library:
//! the image is a plain pixel buffer, the result is exactly reproducible, and clipping is explicit.

use std::path::Path;

use model::grid::{Cell, OccupancyGrid};

use super::palette::{BLUE, GREEN, RED, Rgb};
use super::{PlotError, write_file};

/// Colour of a free cell (map_server's 254).
pub const FREE_COLOUR: Rgb = [254, 254, 254];
/// Colour of an occupied cell.
pub const OCCUPIED_COLOUR: Rgb = [0, 0, 0];
/// Colour of an unknown cell (map_server's 205).
pub const UNKNOWN_COLOUR: Rgb = [205, 205, 205];
/// Colour of the ground-truth path and of its start marker.
pub const TRUTH_COLOUR: Rgb = GREEN;
/// Colour of the estimated (keyframe) path.
pub const ESTIMATE_COLOUR: Rgb = BLUE;
/// Colour of the loop-closure segments.
pub const CLOSURE_COLOUR: Rgb = RED;

/// Largest image `render_map` makes (8192 × 8192): 192 MiB of pixels; a larger request is far more
/// likely a wrong scale than a wish.
pub const MAX_PIXELS: u64 = 1 << 26;

/// Stroke width of the two paths, px: wide enough to see at one pixel per cell.
const PATH_WIDTH: i64 = 2;
/// Stroke width of a loop closure, px: thin, as there can be many of them.
const CLOSURE_WIDTH: i64 = 1;
/// Side of the start marker's filled square, px, without its 1 px black border.
const START_SIDE: i64 = 7;

/// What `map.png` shows. Points are world (x, y) in metres.
#[derive(Debug, Clone, Copy)]
pub struct MapLayers<'a> {
    /// The estimated map.
    pub grid: &'a OccupancyGrid,
    /// Ground-truth path, in time order.
    pub truth: &'a [[f64; 2]],
    /// SLAM keyframe positions, in order.
    pub estimate: &'a [[f64; 2]],
    /// One segment per accepted loop closure.
    pub closures: &'a [([f64; 2], [f64; 2])],
}

/// An 8-bit RGB raster, row-major, row 0 at the top.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[u8; 3]>,
}

impl RgbImage {
    /// The pixel in column `x`, row `y` (0 at the top), or `None` outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        self.pixels
            .get(y as usize * self.width as usize + x as usize)
            .copied()
    }

    /// Sets a pixel at signed coordinates; outside the image nothing happens (this is the clip).
    fn put(&mut self, x: i64, y: i64, colour: Rgb) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return;
        }
        let i = y as usize * self.width as usize + x as usize;
        if let Some(p) = self.pixels.get_mut(i) {
            *p = colour;
        }
    }

    /// A `side`×`side` square whose top-left pixel is `(x, y)`.
    fn square(&mut self, x: i64, y: i64, side: i64, colour: Rgb) {
        for dy in 0..side {
            for dx in 0..side {
                self.put(x + dx, y + dy, colour);
            }
        }
    }
}

/// The grid as an image of `scale`×`scale` pixels per cell, with the paths and closures drawn over
/// it (truth, then estimate, then closures, then the start marker, so that the later ones stay
/// visible where they overlap).
pub fn render_map(layers: &MapLayers, scale: u32) -> Result<RgbImage, PlotError> {
    if scale == 0 {
        return Err(PlotError::Scale(scale));
    }
    let grid = layers.grid;
    let width = grid.width() as u64 * u64::from(scale);
    let height = grid.height() as u64 * u64::from(scale);
    // Both factors are below 2^32 and 2^29 (MAX_CELLS), so the products cannot overflow u64.
    if width.saturating_mul(height) > MAX_PIXELS {
        return Err(PlotError::TooLarge { width, height });
    }
    // Within MAX_PIXELS, so both fit in u32 and the buffer length in usize.
    let mut image = RgbImage {
        width: width as u32,
        height: height as u32,
        pixels: vec![UNKNOWN_COLOUR; (width * height) as usize],
    };

    let s = scale as usize;
    let (w, h) = (grid.width(), grid.height());
    for (i, cell) in grid.cells().iter().enumerate() {
        let colour = match cell {
            Cell::Free => FREE_COLOUR,
            Cell::Occupied => OCCUPIED_COLOUR,
            Cell::Unknown => UNKNOWN_COLOUR,
        };
        let (cx, cy) = (i % w, i / w);
        // Grid row cy (0 at the bottom) is image row block h-1-cy (0 at the top).
        let (px, py) = (cx * s, (h - 1 - cy) * s);
        for row in py..py + s {
            let start = row * width as usize + px;
            image.pixels[start..start + s].fill(colour);
        }
    }

    let px = |p: [f64; 2]| to_pixel(grid, scale, p);
    draw_polyline(
        &mut image,
        layers.truth.iter().map(|&p| px(p)),
        PATH_WIDTH,
        TRUTH_COLOUR,
    );
    draw_polyline(
        &mut image,
        layers.estimate.iter().map(|&p| px(p)),
        PATH_WIDTH,
        ESTIMATE_COLOUR,
    );
    for &(a, b) in layers.closures {
        draw_segment(&mut image, px(a), px(b), CLOSURE_WIDTH, CLOSURE_COLOUR);
    }
    let start = layers.truth.iter().map(|&p| px(p)).find(|&p| is_finite(p));
    let reach = (START_SIDE + 2) as f64;
    let near = |p: [f64; 2]| {
        (-reach..=image.width as f64 + reach).contains(&p[0])
            && (-reach..=image.height as f64 + reach).contains(&p[1])
    };
    if let Some(start) = start.filter(|&p| near(p)) {
        // Anchored like a brush of START_SIDE so that it is centred on the start point; the
        // black border keeps it visible over the green path itself.
        let [x, y] = brush_anchor(start, START_SIDE);
        image.square(x - 1, y - 1, START_SIDE + 2, OCCUPIED_COLOUR);
        image.square(x, y, START_SIDE, TRUTH_COLOUR);
    }
    Ok(image)
}

/// `image` as PNG bytes (8-bit RGB, no metadata chunks, so the bytes depend on the pixels alone).
pub fn encode_png(image: &RgbImage) -> Result<Vec<u8>, PlotError> {
    let expected = u64::from(image.width) * u64::from(image.height);
    if image.width == 0 || image.height == 0 || image.pixels.len() as u64 != expected {
        return Err(PlotError::ImageSize {
            width: image.width,
            height: image.height,
            got: image.pixels.len(),
        });
    }
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, image.width, image.height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(image.pixels.as_flattened())?;
    writer.finish()?;
    Ok(out)
}

/// Renders `layers` (see [`render_map`]) and writes the PNG to `path`.
pub fn write_map_png(path: &Path, layers: &MapLayers, scale: u32) -> Result<(), PlotError> {
    let bytes = encode_png(&render_map(layers, scale)?)?;
    write_file(path, &bytes)
}

/// A world point in continuous image coordinates: pixel (i, j) spans [i, i+1) × [j, j+1), j
/// down from the top. Non-finite in, non-finite out.
fn to_pixel(grid: &OccupancyGrid, scale: u32, point: [f64; 2]) -> [f64; 2] {
    let [u, v] = grid.to_cell_coords(point);
    let s = f64::from(scale);
    [u * s, (grid.height() as f64 - v) * s]
}

fn is_finite(p: [f64; 2]) -> bool {
    p[0].is_finite() && p[1].is_finite()
}

/// Top-left pixel of a `width`-pixel square brush centred on `p`: the `width` pixels along each
/// axis whose centres are nearest `p` (for width 1, the pixel containing `p`).
fn brush_anchor(p: [f64; 2], width: i64) -> [i64; 2] {
    let half = width as f64 / 2.0;
    // p is within the clip box (a few pixels around an image of < 2^26 pixels), so the casts
    // are exact.
    [(p[0] - half).round() as i64, (p[1] - half).round() as i64]
}

/// Connects consecutive finite points (non-finite ones are skipped, not breaks: one lost sample
/// should not cut the path); a lone point is a dot.
fn draw_polyline(
    image: &mut RgbImage,
    points: impl Iterator<Item = [f64; 2]>,
    width: i64,
    colour: Rgb,
) {
    let mut previous: Option<[f64; 2]> = None;
    let mut drew = false;
    for p in points.filter(|&p| is_finite(p)) {
        if let Some(q) = previous {
            draw_segment(image, q, p, width, colour);
            drew = true;
        }
        previous = Some(p);
    }
    if let (Some(p), false) = (previous, drew) {
        draw_segment(image, p, p, width, colour);
    }
}

/// Draws the segment a–b (continuous pixel coordinates) with a square brush, clipped to the
/// image. Clipping comes first so that a far-off point costs nothing and casts stay in range.
fn draw_segment(image: &mut RgbImage, a: [f64; 2], b: [f64; 2], width: i64, colour: Rgb) {
    // The brush reaches `width` pixels from its anchor, so clip to a box that much larger.
    let margin = width as f64 + 1.0;
    let bounds = [
        -margin,
        -margin,
        f64::from(image.width) + margin,
        f64::from(image.height) + margin,
    ];
    let Some((a, b)) = clip_segment(a, b, bounds) else {
        return;
    };
    let [mut x, mut y] = brush_anchor(a, width);
    let [x1, y1] = brush_anchor(b, width);
    // Bresenham over all octants.
    let (dx, dy) = ((x1 - x).abs(), -(y1 - y).abs());
    let (sx, sy) = ((x1 - x).signum(), (y1 - y).signum());
    let mut err = dx + dy;
    loop {
        image.square(x, y, width, colour);
        if x == x1 && y == y1 {
            break;
        }
        let e2 = 2 * err;
        if e2 >= dy {
            err += dy;
            x += sx;
        }
        if e2 <= dx {
            err += dx;
            y += sy;
        }
    }
}

/// Liang–Barsky: the part of a–b inside `[xmin, ymin, xmax, ymax]`, or `None` if none is (or an
/// end is not finite).
fn clip_segment(
    a: [f64; 2],
    b: [f64; 2],
    [xmin, ymin, xmax, ymax]: [f64; 4],
) -> Option<([f64; 2], [f64; 2])> {
    if !(is_finite(a) && is_finite(b)) {
        return None;
    }
    let d = [b[0] - a[0], b[1] - a[1]];
    if !(d[0].is_finite() && d[1].is_finite()) {
        // Ends a vast distance apart on opposite sides: the parametrisation overflows. Halve
        // the problem instead of giving up on a segment that may well cross the image.
        let mid = [a[0] / 2.0 + b[0] / 2.0, a[1] / 2.0 + b[1] / 2.0];
        return match (
            clip_segment(a, mid, [xmin, ymin, xmax, ymax]),
            clip_segment(mid, b, [xmin, ymin, xmax, ymax]),
        ) {
            (Some((p, _)), Some((_, q))) => Some((p, q)),
            (one, None) | (None, one) => one,
        };
    }
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-d[0], a[0] - xmin),
        (d[0], xmax - a[0]),
        (-d[1], a[1] - ymin),
        (d[1], ymax - a[1]),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        [
            (a[0] + t * d[0]).clamp(xmin, xmax),
            (a[1] + t * d[1]).clamp(ymin, ymax),
        ]
    };
    Some((at(t0), at(t1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_the_inside_part() {
        let b = [0.0, 0.0, 10.0, 10.0];
        assert_eq!(
            clip_segment([-5.0, 5.0], [15.0, 5.0], b),
            Some(([0.0, 5.0], [10.0, 5.0]))
        );
        assert_eq!(
            clip_segment([2.0, 3.0], [4.0, 5.0], b),
            Some(([2.0, 3.0], [4.0, 5.0]))
        );
        assert_eq!(clip_segment([-5.0, -5.0], [-1.0, 20.0], b), None);
        assert_eq!(clip_segment([f64::NAN, 0.0], [1.0, 1.0], b), None);
        // Overflowing span, crossing the box: still clipped to the crossing.
        let (p, q) = clip_segment([-f64::MAX, 5.0], [f64::MAX, 5.0], b).unwrap();
        assert_eq!((p, q), ([0.0, 5.0], [10.0, 5.0]));
    }

    #[test]
    fn the_brush_centres_on_the_point() {
        assert_eq!(brush_anchor([5.3, 5.7], 1), [5, 5]);
        assert_eq!(brush_anchor([5.3, 5.7], 2), [4, 5]);
        assert_eq!(brush_anchor([5.5, 5.5], 7), [2, 2]);
    }
}
