//! map.png and the SVG line charts: pixels at hand-computed places on a hand-made grid, the PNG
//! round trip, and the elements, clipping and determinism of the charts.

mod common;

use std::io::Cursor;
use std::path::PathBuf;

use eval::plot::{
    Band, BandPoint, CHART_SIZE, CLOSURE_COLOUR, ESTIMATE_COLOUR, FREE_COLOUR, LineChart,
    MapLayers, OCCUPIED_COLOUR, PlotError, RgbImage, TRUTH_COLOUR, UNKNOWN_COLOUR, encode_png,
    line_chart_svg, render_map, write_line_chart_svg, write_map_png,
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
    common::grid_from_rows(&ROWS, RES, ORIGIN)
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

fn series(name: &str, n: usize, offset: f64, std: Option<f64>) -> Band {
    Band {
        name: name.to_string(),
        points: (0..n)
            .map(|i| {
                let x = i as f64 * 10.0;
                BandPoint {
                    x,
                    mean: offset + 100.0 * (-x / 200.0).exp(),
                    std: std.map(|s| s * (1.0 + x / 100.0)),
                }
            })
            .collect(),
    }
}

fn chart<'a>(series: &'a [Band], y_range: Option<(f64, f64)>) -> LineChart<'a> {
    LineChart {
        title: "Map entropy",
        x_label: "time [s]",
        y_label: "entropy [bits]",
        series,
        y_range,
    }
}

/// The `points` lists of every `<tag …>` element, as pixel pairs.
fn element_points(svg: &str, tag: &str) -> Vec<Vec<(f64, f64)>> {
    elements(svg, tag, "")
}

/// The series' lines and legend samples: the chart's only 2 px polylines (axes and ticks are 1 px).
fn data_lines(svg: &str) -> Vec<Vec<(f64, f64)>> {
    elements(svg, "polyline", r#"stroke-width="2""#)
}

/// The `points` lists of every `<tag …>` element whose attributes contain `needle`.
fn elements(svg: &str, tag: &str, needle: &str) -> Vec<Vec<(f64, f64)>> {
    svg.split(&format!("<{tag} "))
        .skip(1)
        .map(|element| &element[..element.find('>').unwrap()])
        .filter(|element| element.contains(needle))
        .map(|element| {
            let list = element.split("points=\"").nth(1).unwrap();
            let list = &list[..list.find('"').unwrap()];
            list.split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect()
}

fn on_canvas(svg: &str) -> bool {
    let (w, h) = (f64::from(CHART_SIZE.0), f64::from(CHART_SIZE.1));
    ["polyline", "polygon"].iter().all(|tag| {
        element_points(svg, tag)
            .iter()
            .flatten()
            .all(|&(x, y)| (0.0..=w).contains(&x) && (0.0..=h).contains(&y))
    })
}

#[test]
fn chart_has_lines_bands_legend_and_texts() {
    let s = [
        series("active (ours)", 30, 0.0, Some(4.0)),
        series("random walk", 30, 20.0, Some(6.0)),
        series("frontier, no std", 30, 40.0, None),
    ];
    let svg = line_chart_svg(&chart(&s, None)).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..40]);
    assert!(svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains(r#"width="800" height="500""#));
    for text in [
        "active (ours)",
        "random walk",
        "frontier, no std",
        "Map entropy",
        "time [s]",
        "entropy [bits]",
    ] {
        assert!(
            svg.contains(&format!(">\n{text}\n</text>")),
            "no text {text}"
        );
    }
    // One band per series with a std, in its colour at the band opacity.
    let polygons = element_points(&svg, "polygon");
    assert_eq!(polygons.len(), 2);
    assert_eq!(
        svg.matches(r##"<polygon opacity="0.18" fill="#1F77B4""##)
            .count(),
        1
    );
    assert_eq!(
        svg.matches(r##"<polygon opacity="0.18" fill="#FF7F0E""##)
            .count(),
        1
    );
    // Each band has both edges: 30 points up and 30 back.
    assert!(
        polygons.iter().all(|p| p.len() == 60),
        "{:?}",
        polygons.iter().map(Vec::len).collect::<Vec<_>>()
    );
    // A line per series and a legend sample per series, each in the series' colour.
    assert_eq!(data_lines(&svg).len(), 6);
    for colour in ["#1F77B4", "#FF7F0E", "#2CA02C"] {
        assert_eq!(
            svg.matches(&format!(r#"stroke="{colour}" stroke-width="2""#))
                .count(),
            2,
            "{colour}"
        );
    }
    assert!(on_canvas(&svg));
    assert_eq!(line_chart_svg(&chart(&s, None)).unwrap(), svg);
}

#[test]
fn band_gaps_split_bands_and_nan_points_are_skipped() {
    let mut s = series("gappy", 20, 0.0, Some(3.0));
    s.points[5].std = None;
    s.points[12].std = Some(f64::NAN);
    s.points[8].mean = f64::NAN;
    s.points[9].x = f64::INFINITY;
    let svg = line_chart_svg(&chart(std::slice::from_ref(&s), None)).unwrap();
    // Runs 0..5, 6..12 (points 6, 7, 10 and 11: 8 and 9 are dropped) and 13..20.
    let polygons = element_points(&svg, "polygon");
    assert_eq!(
        polygons.iter().map(Vec::len).collect::<Vec<_>>(),
        [10, 8, 14]
    );
    // The line goes on across all of that: 18 finite points; then the legend sample.
    let lines = data_lines(&svg);
    assert_eq!(lines.iter().map(Vec::len).collect::<Vec<_>>(), [18, 2]);
}

#[test]
fn fixed_y_range_clips_and_bad_ranges_are_errors() {
    let s = [
        series("high", 30, 0.0, Some(30.0)),
        series("far off", 5, 1e6, Some(1.0)),
    ];
    let svg = line_chart_svg(&chart(&s, Some((0.0, 60.0)))).unwrap();
    assert!(on_canvas(&svg));
    // "far off" is wholly above the range: only its legend sample remains, and no band.
    assert_eq!(element_points(&svg, "polygon").len(), 1);
    assert_eq!(svg.matches(r##"stroke="#FF7F0E""##).count(), 1);
    // Clipping keeps the band inside the plot: its top edge is flat where it was cut.
    let band = &element_points(&svg, "polygon")[0];
    let top = band.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    assert!(band.iter().filter(|p| p.1 == top).count() >= 2);

    // A vast segment wholly below the range: rounding in the clip once kept its end (4·10⁸ spans
    // below the frame), on which plotters overflowed.
    let vast = [Band {
        name: "vast".into(),
        points: vec![
            BandPoint {
                x: -f64::MAX,
                mean: -f64::MAX,
                std: None,
            },
            BandPoint {
                x: 0.0,
                mean: -3.1e16,
                std: None,
            },
        ],
    }];
    let svg = line_chart_svg(&chart(&vast, Some((-4.5e7, -0.05)))).unwrap();
    assert!(on_canvas(&svg));
    assert_eq!(data_lines(&svg).len(), 1, "only the legend sample");

    for bad in [
        (1.0, 1.0),
        (2.0, 1.0),
        (f64::NAN, 1.0),
        (0.0, f64::INFINITY),
        (-f64::MAX, f64::MAX),
    ] {
        assert!(
            matches!(
                line_chart_svg(&chart(&s, Some(bad))),
                Err(PlotError::YRange(..))
            ),
            "{bad:?}"
        );
    }
}

#[test]
fn empty_and_degenerate_charts_do_not_panic() {
    // No series: empty axes.
    let svg = line_chart_svg(&chart(&[], None)).unwrap();
    assert!(svg.starts_with("<svg"));
    assert!(!svg.contains("<polygon") && data_lines(&svg).is_empty());

    // All NaN: empty axes, the series still in the legend (its sample the only polyline).
    let nan = Band {
        name: "all NaN".into(),
        points: vec![
            BandPoint {
                x: f64::NAN,
                mean: 1.0,
                std: Some(1.0),
            },
            BandPoint {
                x: 1.0,
                mean: f64::NAN,
                std: None,
            },
        ],
    };
    let svg = line_chart_svg(&chart(std::slice::from_ref(&nan), None)).unwrap();
    assert!(svg.contains(">\nall NaN\n</text>"));
    assert_eq!(data_lines(&svg).len(), 1);
    assert!(!svg.contains("<polygon"));

    let one = |x: f64, mean: f64, std: Option<f64>| Band {
        name: "one".into(),
        points: vec![BandPoint { x, mean, std }],
    };
    let flat = Band {
        name: "flat".into(),
        points: (0..4)
            .map(|_| BandPoint {
                x: 2.0,
                mean: 0.0,
                std: Some(0.0),
            })
            .collect(),
    };
    let cases = [
        vec![one(3.0, 5.0, Some(1.0))],
        vec![one(0.0, 0.0, None)],
        vec![flat],
        vec![one(1e300, -1e300, Some(1e300))],
        vec![one(1e-300, 1e-300, Some(f64::MAX))],
        vec![series("a", 3, 0.0, Some(-2.0)), one(5.0, 1e15, None)],
    ];
    for case in &cases {
        let svg = line_chart_svg(&chart(case, None)).unwrap();
        assert!(svg.starts_with("<svg") && on_canvas(&svg));
    }
    // Fixed ranges tiny, vast or far from zero.
    let s = [series("a", 5, 0.0, Some(1.0))];
    for range in [
        (0.0, 1e-300),
        (5e-324, 1e-323),
        (1e15, 1e15 + 0.125),
        (1e9, 1e9 + 1e-6),
        (-1e300, 1e300),
        (1e300, 1.0000001e300),
    ] {
        let svg = line_chart_svg(&chart(&s, Some(range))).unwrap();
        assert!(on_canvas(&svg), "{range:?}");
    }
    // A lone point is drawn as a dot.
    assert!(
        line_chart_svg(&chart(&cases[0], None))
            .unwrap()
            .contains("<circle")
    );
    // A span that overflows cannot be scaled.
    let wide = [Band {
        name: "wide".into(),
        points: vec![
            BandPoint {
                x: -f64::MAX,
                mean: 0.0,
                std: None,
            },
            BandPoint {
                x: f64::MAX,
                mean: 0.0,
                std: None,
            },
        ],
    }];
    assert!(matches!(
        line_chart_svg(&chart(&wide, None)),
        Err(PlotError::DataRange { axis: "x", .. })
    ));
}

#[test]
fn names_are_escaped_and_charts_written() {
    let s = [series("a<b & \"c\"", 5, 0.0, Some(1.0))];
    let svg = line_chart_svg(&chart(&s, None)).unwrap();
    assert!(svg.contains("a&lt;b &amp; &quot;c&quot;"));
    let dir = scratch("svg");
    let path = dir.join("entropy_vs_time.svg");
    write_line_chart_svg(&path, &chart(&s, None)).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), svg);
    let missing = dir.join("none").join("x.svg");
    assert!(matches!(
        write_line_chart_svg(&missing, &chart(&s, None)),
        Err(PlotError::Io { path, .. }) if path == missing
    ));
    std::fs::remove_dir_all(dir).unwrap();
}

/// Random series, ranges and paths, with NaN, ±∞, ±MAX, subnormals and everything between:
/// never a panic, and whatever is drawn stays on the canvas.
#[test]
fn random_inputs_never_panic() {
    let mut state: u64 = 0x1234_5678_9abc_def0;
    let mut next = move || {
        // xorshift64
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    const SPECIAL: [f64; 16] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        3.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::MAX,
        -f64::MAX,
        f64::MIN_POSITIVE,
        5e-324,
        1e15,
        1e-15,
        1e300,
    ];
    // A special value one time in four, else any sign and magnitude from 1e-20 to 1e20.
    let value = |r: u64| {
        if r.is_multiple_of(4) {
            SPECIAL[(r >> 8) as usize % SPECIAL.len()]
        } else {
            ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10f64.powi(((r >> 3) % 40) as i32 - 20)
        }
    };
    let g = grid();
    let mut drawn = 0;
    for _ in 0..2000 {
        let series: Vec<Band> = (0..next() % 6)
            .map(|k| Band {
                name: format!("s{k}"),
                points: (0..next() % 12)
                    .map(|_| BandPoint {
                        x: value(next()),
                        mean: value(next()),
                        std: (!next().is_multiple_of(3)).then(|| value(next())),
                    })
                    .collect(),
            })
            .collect();
        let y_range = next()
            .is_multiple_of(3)
            .then(|| (value(next()), value(next())));
        if let Ok(svg) = line_chart_svg(&chart(&series, y_range)) {
            assert!(on_canvas(&svg), "{y_range:?} {series:?}");
            drawn += 1;
        }
        let path: Vec<[f64; 2]> = (0..next() % 8)
            .map(|_| [value(next()) * 0.1, value(next())])
            .collect();
        let closures: Vec<_> = path.windows(2).map(|w| (w[0], w[1])).collect();
        let scale = 1 + (next() % 5) as u32;
        let image = render_map(&layers(&g, &path, &path, &closures), scale).unwrap();
        assert_eq!(image.pixels.len(), 40 * 24 * (scale * scale) as usize / 16);
        encode_png(&image).unwrap();
    }
    // Most inputs draw (the rest are bad y ranges or overflowing spans).
    assert!(drawn > 800, "{drawn} of 2000 drawn");
}

/// Writes a sample map and chart for looking at:
/// `cargo test -p eval --test plot -- --ignored`, then open `$TMPDIR/eval-plot-samples/`.
#[test]
#[ignore = "writes sample pictures to look at"]
fn write_samples() {
    let dir = std::env::temp_dir().join("eval-plot-samples");
    std::fs::create_dir_all(&dir).unwrap();
    // A 60×40 room at 5 cm with walls, an unknown corner and an L-shaped truth.
    let (w, h) = (60, 40);
    let mut g = OccupancyGrid::new(w, h, 0.05, [-1.0, -0.5], Cell::Free).unwrap();
    for x in 0..w {
        for y in 0..h {
            let cell = if x == 0 || y == 0 || x == w - 1 || y == h - 1 || (x == 30 && y < 25) {
                Cell::Occupied
            } else if x > 45 && y > 28 {
                Cell::Unknown
            } else {
                continue;
            };
            g.set(model::grid::CellIndex::new(x, y), cell);
        }
    }
    // Starts bottom-left, goes up the left half (y up: towards the image top), then right.
    let truth: Vec<[f64; 2]> = (0..=40)
        .map(|i| {
            let t = f64::from(i) / 40.0;
            if t < 0.5 {
                [-0.75, -0.25 + 3.0 * t]
            } else {
                [-0.75 + 3.0 * (t - 0.5) * 2.0 / 3.0 * 1.5, 1.25]
            }
        })
        .collect();
    let estimate: Vec<[f64; 2]> = truth
        .iter()
        .enumerate()
        .step_by(4)
        .map(|(i, p)| [p[0] + 0.004 * i as f64, p[1] - 0.003 * i as f64])
        .collect();
    let closures = [(estimate[2], estimate[8])];
    write_map_png(
        &dir.join("map.png"),
        &layers(&g, &truth, &estimate, &closures),
        4,
    )
    .unwrap();
    let s = [
        series("active (ours)", 40, 0.0, Some(4.0)),
        series("random walk", 40, 20.0, Some(6.0)),
        series("frontier", 40, 40.0, Some(3.0)),
    ];
    write_line_chart_svg(&dir.join("chart.svg"), &chart(&s, None)).unwrap();
    // A sweep report's eight rising curves with bands, and a run's explored share.
    let rising: Vec<Band> = (0..8)
        .map(|k| Band {
            name: format!("planner {k}, camera {}", ["fixed", "active"][k % 2]),
            points: (0..=60)
                .map(|i| {
                    let x = f64::from(i) * 5.0;
                    let rate = 0.004 + 0.0015 * k as f64;
                    BandPoint {
                        x,
                        mean: 1.0 - (-rate * x).exp(),
                        std: Some(0.02 + 0.01 * (k % 3) as f64),
                    }
                })
                .collect(),
        })
        .collect();
    let report = LineChart {
        title: "E1, small house: explored share",
        x_label: "time [s]",
        y_label: "explored",
        series: &rising,
        y_range: None,
    };
    write_line_chart_svg(&dir.join("report.svg"), &report).unwrap();
    let one = [Band {
        name: "explored".into(),
        points: rising[3]
            .points
            .iter()
            .map(|p| BandPoint { std: None, ..*p })
            .collect(),
    }];
    let explored = LineChart {
        series: &one,
        y_range: Some((0.0, 1.0)),
        ..report
    };
    write_line_chart_svg(&dir.join("explored_vs_time.svg"), &explored).unwrap();
}
