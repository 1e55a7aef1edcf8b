//! map.png: pixels at hand-computed places on a hand-made grid, clipping, and the PNG round trip.

use std::io::Cursor;
use std::path::PathBuf;

use eval::plot::{
    CLOSURE_COLOUR, ESTIMATE_COLOUR, FREE_COLOUR, MapLayers, OCCUPIED_COLOUR, PlotError, RgbImage,
    TRUTH_COLOUR, UNKNOWN_COLOUR, encode_png, render_map, write_map_png,
};
use model::grid::{Cell, OccupancyGrid};

const RES: f64 = 0.1;
const ORIGIN: [f64; 2] = [-1.0, 2.0];
const SCALE: u32 = 4;

/// 10×6 cells written top row first (as drawn): 'O' occupied, '.' unknown, 'F' free.
/// Occupied (2, 5) is in the top row and unknown (7, 0) in the bottom row, while (2, 0) and
/// (7, 5) are free: an image flipped the wrong way round would swap them.
const ROWS: [&str; 6] = [
    "FFOFFFFFFF", // y = 5
    "FFFFFFFFFF",
    "FFFFFFFFFF",
    "FFFFFFFFFF",
    "FFFFFFFFFF",
    "FFFFFFF.FF", // y = 0
];

fn grid() -> OccupancyGrid {
    let cells = ROWS
        .iter()
        .rev()
        .flat_map(|r| {
            r.chars().map(|c| match c {
                'F' => Cell::Free,
                'O' => Cell::Occupied,
                _ => Cell::Unknown,
            })
        })
        .collect();
    OccupancyGrid::from_cells(10, 6, RES, ORIGIN, cells).unwrap()
}

/// World centre of cell (x, y).
fn centre(x: usize, y: usize) -> [f64; 2] {
    [
        ORIGIN[0] + (x as f64 + 0.5) * RES,
        ORIGIN[1] + (y as f64 + 0.5) * RES,
    ]
}

fn layers<'a>(
    grid: &'a OccupancyGrid,
    truth: &'a [[f64; 2]],
    estimate: &'a [[f64; 2]],
    closures: &'a [([f64; 2], [f64; 2])],
) -> MapLayers<'a> {
    MapLayers {
        grid,
        truth,
        estimate,
        closures,
    }
}

fn px(image: &RgbImage, x: u32, y: u32) -> [u8; 3] {
    image.pixel(x, y).unwrap()
}

/// Every pixel of the `SCALE`-pixel block of cell (x, y), y counted from the grid's bottom.
fn cell_block(x: usize, y: usize) -> impl Iterator<Item = (u32, u32)> {
    let s = SCALE as usize;
    let (col, row) = (x * s, (ROWS.len() - 1 - y) * s);
    (row..row + s).flat_map(move |r| (col..col + s).map(move |c| (c as u32, r as u32)))
}

#[test]
fn map_cells_have_their_colours_with_y_up() {
    let g = grid();
    let image = render_map(&layers(&g, &[], &[], &[]), SCALE).unwrap();
    assert_eq!((image.width, image.height), (40, 24));
    assert_eq!(image.pixels.len(), 40 * 24);
    // Occupied (2, 5): the grid's top row, so image rows 0..4, columns 8..12.
    assert_eq!(px(&image, 8, 0), OCCUPIED_COLOUR);
    assert_eq!(px(&image, 11, 3), OCCUPIED_COLOUR);
    assert_eq!(px(&image, 12, 0), FREE_COLOUR);
    assert_eq!(px(&image, 8, 4), FREE_COLOUR);
    // Unknown (7, 0): the bottom row, image rows 20..24, columns 28..32.
    assert_eq!(px(&image, 28, 20), UNKNOWN_COLOUR);
    assert_eq!(px(&image, 31, 23), UNKNOWN_COLOUR);
    // Their mirror images are free.
    assert_eq!(px(&image, 9, 21), FREE_COLOUR);
    assert_eq!(px(&image, 29, 1), FREE_COLOUR);
    // And nothing else is anything but free.
    for y in 0..6 {
        for x in 0..10 {
            let want = match (x, y) {
                (2, 5) => OCCUPIED_COLOUR,
                (7, 0) => UNKNOWN_COLOUR,
                _ => FREE_COLOUR,
            };
            for (c, r) in cell_block(x, y) {
                assert_eq!(px(&image, c, r), want, "cell ({x}, {y}) pixel ({c}, {r})");
            }
        }
    }
    assert_eq!(FREE_COLOUR, [254, 254, 254]);
    assert_eq!(UNKNOWN_COLOUR, [205, 205, 205]);
    assert_ne!(TRUTH_COLOUR, ESTIMATE_COLOUR);
}

#[test]
fn truth_path_is_drawn_on_its_segment_and_nowhere_else() {
    let g = grid();
    // Cell centres (1, 1) and (8, 4): pixels (6, 18) and (34, 6) at 4 px per cell.
    let truth = [centre(1, 1), centre(8, 4)];
    let image = render_map(&layers(&g, &truth, &[], &[]), SCALE).unwrap();
    let (a, b) = ((6.0, 18.0), (34.0, 6.0));
    for t in [0.25, 0.5, 0.75] {
        let (x, y) = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
        assert_eq!(
            px(&image, x as u32, y as u32),
            TRUTH_COLOUR,
            "t = {t}: ({x}, {y})"
        );
    }
    let mut painted = 0;
    for r in 0..image.height {
        for c in 0..image.width {
            let (x, y) = (f64::from(c) + 0.5, f64::from(r) + 0.5);
            // Distance from the pixel centre to the segment.
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let t = (((x - a.0) * dx + (y - a.1) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            let d = (x - a.0 - t * dx).hypot(y - a.1 - t * dy);
            // The start marker: a 7 px square with a 1 px border around (6, 18).
            let at_start = (x - a.0).abs() <= 5.0 && (y - a.1).abs() <= 5.0;
            let p = px(&image, c, r);
            if p == TRUTH_COLOUR {
                painted += 1;
                assert!(
                    d <= 2.0 || at_start,
                    "pixel ({c}, {r}) is {d} px off the path"
                );
            }
        }
    }
    // A 2 px line about 30 px long, plus the marker: neither a dot nor a smear.
    assert!((55..=110).contains(&painted), "{painted} truth pixels");
}

#[test]
fn truth_start_is_a_bordered_square() {
    let g = grid();
    // Pixel coordinates (18.25, 14.25) and (26.25, 14.25), a quarter pixel off the corners so
    // that no rounding is a tie: x = -1 + 18.25 / 40, y = 2 + (6 - 14.25 / 4) · 0.1.
    let truth = [[-0.54375, 2.24375], [-0.34375, 2.24375]];
    let image = render_map(&layers(&g, &truth, &[], &[]), SCALE).unwrap();
    // The 7 px square nearest centred on the start spans columns 15..22 and rows 11..18, its
    // black border columns 14 and 22, rows 10 and 18.
    for i in 0..7 {
        assert_eq!(px(&image, 15 + i, 11), TRUTH_COLOUR, "({}, 11)", 15 + i);
        assert_eq!(px(&image, 15, 11 + i), TRUTH_COLOUR, "(15, {})", 11 + i);
        assert_eq!(px(&image, 21, 11 + i), TRUTH_COLOUR, "(21, {})", 11 + i);
    }
    for i in 0..9 {
        assert_eq!(px(&image, 14 + i, 10), OCCUPIED_COLOUR, "({}, 10)", 14 + i);
        assert_eq!(px(&image, 14 + i, 18), OCCUPIED_COLOUR, "({}, 18)", 14 + i);
        assert_eq!(px(&image, 14, 10 + i), OCCUPIED_COLOUR, "(14, {})", 10 + i);
        assert_eq!(px(&image, 22, 10 + i), OCCUPIED_COLOUR, "(22, {})", 10 + i);
    }
    assert_eq!(px(&image, 13, 14), FREE_COLOUR);
    assert_eq!(px(&image, 18, 9), FREE_COLOUR);
    // The path runs on to (26.25, 14.25), 2 px wide (rows 13 and 14), with no marker at its end.
    assert_eq!(px(&image, 24, 13), TRUTH_COLOUR);
    assert_eq!(px(&image, 26, 14), TRUTH_COLOUR);
    assert_eq!(px(&image, 24, 12), FREE_COLOUR);
    assert_eq!(px(&image, 24, 15), FREE_COLOUR);
    assert_eq!(px(&image, 27, 14), FREE_COLOUR);
}

#[test]
fn estimate_and_closures_have_their_own_colours() {
    let g = grid();
    // A vertical estimate down column 5 (pixel x 22) and a horizontal closure at pixel y 18.25
    // (y = 2 + (6 - 18.25 / 4) · 0.1), from x 6 to x 34.
    let estimate = [centre(5, 5), centre(5, 3)];
    let closures = [([-0.85, 2.14375], [-0.15, 2.14375])];
    let image = render_map(&layers(&g, &[], &estimate, &closures), SCALE).unwrap();
    assert_eq!(px(&image, 22, 4), ESTIMATE_COLOUR);
    assert_eq!(px(&image, 21, 4), ESTIMATE_COLOUR);
    assert_eq!(px(&image, 24, 4), FREE_COLOUR);
    assert_eq!(px(&image, 12, 18), CLOSURE_COLOUR);
    // A closure is 1 px wide.
    assert_eq!(px(&image, 12, 17), FREE_COLOUR);
    assert_eq!(px(&image, 12, 19), FREE_COLOUR);
    assert!(!image.pixels.contains(&TRUTH_COLOUR));
}

#[test]
fn points_outside_the_map_are_clipped_not_a_panic() {
    let g = grid();
    let far = [
        [-1e6, centre(0, 2)[1]],
        [1e6, centre(0, 2)[1]],
        [f64::NAN, 0.0],
        [f64::INFINITY, 3.0],
        [f64::MAX, -f64::MAX],
        [-100.0, -100.0],
        [1e300, 1e300],
    ];
    let closures = [
        ([f64::MAX, f64::MAX], [-f64::MAX, -f64::MAX]),
        ([f64::NAN, 1.0], [0.0, 0.0]),
        ([-1e9, 0.0], [-1e9 + 1.0, 0.0]),
    ];
    let image = render_map(&layers(&g, &far, &far, &closures), SCALE).unwrap();
    assert_eq!((image.width, image.height), (40, 24));
    // The first segment crosses the whole map along row 2 (pixel y 14), then comes the estimate
    // over it; the part kept by the clip is drawn.
    assert_eq!(px(&image, 3, 14), ESTIMATE_COLOUR);
    assert_eq!(px(&image, 37, 14), ESTIMATE_COLOUR);

    // Only non-finite points, a lone point, no points: nothing to draw is no error.
    let nan = [[f64::NAN, f64::NAN]];
    let plain = render_map(&layers(&g, &[], &[], &[]), SCALE).unwrap();
    assert_eq!(
        render_map(&layers(&g, &nan, &nan, &[]), SCALE).unwrap(),
        plain
    );
    let lone = [centre(5, 2)];
    let dot = render_map(&layers(&g, &[], &lone, &[]), 1).unwrap();
    assert_eq!(
        dot.pixels.iter().filter(|&&p| p == ESTIMATE_COLOUR).count(),
        4
    );
}

#[test]
fn bad_scales_are_errors() {
    let g = grid();
    assert!(matches!(
        render_map(&layers(&g, &[], &[], &[]), 0),
        Err(PlotError::Scale(0))
    ));
    let big = OccupancyGrid::new(1000, 1000, 0.05, [0.0; 2], Cell::Free).unwrap();
    assert!(matches!(
        render_map(&layers(&big, &[], &[], &[]), 100),
        Err(PlotError::TooLarge {
            width: 100_000,
            height: 100_000
        })
    ));
    assert!(matches!(
        render_map(&layers(&big, &[], &[], &[]), u32::MAX),
        Err(PlotError::TooLarge { .. })
    ));
}

#[test]
fn png_round_trips_and_is_deterministic() {
    let g = grid();
    let truth = [centre(1, 1), centre(8, 4), centre(2, 3)];
    let estimate = [centre(1, 2), centre(7, 4)];
    let closures = [(centre(1, 2), centre(7, 4))];
    let l = layers(&g, &truth, &estimate, &closures);
    let image = render_map(&l, SCALE).unwrap();
    let bytes = encode_png(&image).unwrap();
    assert_eq!(encode_png(&render_map(&l, SCALE).unwrap()).unwrap(), bytes);

    let mut reader = png::Decoder::new(Cursor::new(&bytes)).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (image.width, image.height));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    assert_eq!(&buf[..info.buffer_size()], image.pixels.as_flattened());

    let dir = scratch("png");
    let path = dir.join("map.png");
    write_map_png(&path, &l, SCALE).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
    let missing = dir.join("no-such-dir").join("map.png");
    let err = write_map_png(&missing, &l, SCALE).unwrap_err();
    assert!(matches!(err, PlotError::Io { ref path, .. } if *path == missing));
    assert!(err.to_string().contains("no-such-dir"), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn inconsistent_images_are_not_encoded() {
    for (width, height, n) in [(2, 2, 3), (0, 0, 0), (0, 5, 0), (u32::MAX, u32::MAX, 1)] {
        let image = RgbImage {
            width,
            height,
            pixels: vec![[0; 3]; n],
        };
        assert!(
            matches!(encode_png(&image), Err(PlotError::ImageSize { .. })),
            "{width}×{height} with {n}"
        );
    }
}

fn scratch(what: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("eval-plot-{what}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
