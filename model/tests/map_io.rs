//! Reading map_server maps: P2 and P5, negate, thresholds, 8- and 16-bit samples, modes, row order,
//! image paths, and the paper's two ground-truth maps (read from `../shared/worlds/` when present).

use std::fs;
use std::path::{Path, PathBuf};

use model::grid::{Cell, CellIndex};
use model::map_io::{self, MapError, MapFile, PgmError};

/// A fresh directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("map_io")
        .join(test);
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn yaml(image: &str, extra: &str) -> String {
    format!(
        "image: {image}\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n\
         occupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}"
    )
}

fn write_map(dir: &Path, name: &str, yaml_text: &str, image: &[u8]) -> PathBuf {
    fs::write(dir.join(format!("{name}.pgm")), image).unwrap();
    let path = dir.join(format!("{name}.yaml"));
    fs::write(&path, yaml_text).unwrap();
    path
}

fn p5(width: usize, height: usize, maxval: u16, samples: &[u16]) -> Vec<u8> {
    let mut out = format!("P5\n{width} {height}\n{maxval}\n").into_bytes();
    for &s in samples {
        if maxval < 256 {
            out.push(s as u8);
        } else {
            out.extend(s.to_be_bytes());
        }
    }
    out
}

fn p2(width: usize, height: usize, maxval: u16, samples: &[u16]) -> Vec<u8> {
    let body: Vec<String> = samples.iter().map(u16::to_string).collect();
    format!(
        "P2\n# a comment\n{width} {height}\n{maxval}\n{}\n",
        body.join(" ")
    )
    .into_bytes()
}

/// The cells of a loaded map from the top row down, as letters: F, O, U.
fn picture(map: &MapFile) -> Vec<String> {
    let g = &map.grid;
    (0..g.height())
        .rev()
        .map(|y| {
            (0..g.width())
                .map(|x| match g.get(CellIndex::new(x, y)).unwrap() {
                    Cell::Free => 'F',
                    Cell::Occupied => 'O',
                    Cell::Unknown => 'U',
                })
                .collect()
        })
        .collect()
}

/// A 3×2 image: top row occupied, unknown, free; bottom row free, free, occupied.
const SAMPLES: [u16; 6] = [0, 205, 254, 255, 254, 10];

#[test]
fn p2_and_p5_read_alike_with_the_image_top_as_the_map_top() {
    let dir = scratch("p2_p5");
    let a = map_io::load(&write_map(
        &dir,
        "a",
        &yaml("a.pgm", ""),
        &p5(3, 2, 255, &SAMPLES),
    ))
    .unwrap();
    let b = map_io::load(&write_map(
        &dir,
        "b",
        &yaml("b.pgm", ""),
        &p2(3, 2, 255, &SAMPLES),
    ))
    .unwrap();
    assert_eq!(a.grid, b.grid);
    assert_eq!(picture(&a), ["OUF", "FFO"]);
    // Row 0 of the grid is the bottom of the image; the origin is its lower-left corner.
    let g = &a.grid;
    assert_eq!(
        (g.width(), g.height(), g.resolution(), g.origin()),
        (3, 2, 0.5, [-1.0, 2.0])
    );
    assert_eq!(g.cell_at([-0.9, 2.1]), Cell::Free);
    assert_eq!(g.cell_at([0.4, 2.1]), Cell::Occupied);
    assert_eq!(g.cell_at([-0.9, 2.9]), Cell::Occupied);
    assert_eq!(g.cell_at([-0.4, 2.9]), Cell::Unknown);
    assert_eq!(a.image_path, dir.join("a.pgm"));
    let counts = g.counts();
    assert_eq!((counts.free, counts.occupied, counts.unknown), (3, 2, 1));
}

#[test]
fn negate_swaps_black_and_white() {
    let dir = scratch("negate");
    let text = yaml("n.pgm", "").replace("negate: 0", "negate: 1");
    let map = map_io::load(&write_map(&dir, "n", &text, &p5(3, 2, 255, &SAMPLES))).unwrap();
    // p = v / 255: 0 and 10 are free, 254 and 255 occupied, 205 (0.804) occupied.
    assert_eq!(picture(&map), ["FOO", "OOF"]);
}

#[test]
fn thresholds_are_strict_as_in_map_server() {
    let dir = scratch("thresholds");
    // p = (255 − v) / 255 for v = 89 is 0.651 > 0.65: occupied; v = 90 gives 0.647: unknown.
    // v = 205 gives 0.19608 > 0.196: unknown; v = 206 gives 0.1922 < 0.196: free.
    let samples = [89, 90, 205, 206];
    let map = map_io::load(&write_map(
        &dir,
        "t",
        &yaml("t.pgm", ""),
        &p5(4, 1, 255, &samples),
    ))
    .unwrap();
    assert_eq!(picture(&map), ["OUUF"]);
    // At exactly a threshold the cell is unknown: p = 0.2 with free_thresh 0.2 and p = 0.6 with
    // occupied_thresh 0.6 (v = 204 and v = 102).
    let text = yaml("u.pgm", "")
        .replace("0.65", "0.6")
        .replace("0.196", "0.2");
    let map = map_io::load(&write_map(
        &dir,
        "u",
        &text,
        &p5(4, 1, 255, &[204, 102, 205, 101]),
    ))
    .unwrap();
    assert_eq!(picture(&map), ["UUF".to_owned() + "O"]);
}

#[test]
fn sixteen_bit_maps_scale_by_maxval() {
    let dir = scratch("sixteen");
    // maxval 65535: p = (65535 − v) / 65535.
    let samples = [0, 52_428, 65_535, 65_534, 22_937, 22_938];
    let expected = ["OUF", "FOU"];
    let a = map_io::load(&write_map(
        &dir,
        "a",
        &yaml("a.pgm", ""),
        &p5(3, 2, 65_535, &samples),
    ))
    .unwrap();
    let b = map_io::load(&write_map(
        &dir,
        "b",
        &yaml("b.pgm", ""),
        &p2(3, 2, 65_535, &samples),
    ))
    .unwrap();
    assert_eq!(picture(&a), expected);
    assert_eq!(a.grid, b.grid);
    // A small maxval scales the same way: 0 occupied, 7 of 15 unknown (p 0.53), 15 free.
    let c = map_io::load(&write_map(
        &dir,
        "c",
        &yaml("c.pgm", ""),
        &p2(3, 1, 15, &[0, 7, 15]),
    ))
    .unwrap();
    assert_eq!(picture(&c), ["OUF"]);
}

#[test]
fn scale_and_raw_modes() {
    let dir = scratch("modes");
    let samples = [0, 205, 254, 255, 128, 10];
    let scale = yaml("s.pgm", "mode: scale\n");
    let trinary = yaml("t.pgm", "mode: trinary\n");
    let s = map_io::load(&write_map(&dir, "s", &scale, &p5(3, 2, 255, &samples))).unwrap();
    let t = map_io::load(&write_map(&dir, "t", &trinary, &p5(3, 2, 255, &samples))).unwrap();
    assert_eq!(
        s.grid, t.grid,
        "scale grades only what a three-state grid keeps unknown"
    );
    // Raw: the value is the occupancy in percent; above 100 unknown.
    let raw = yaml("r.pgm", "mode: raw\n");
    let r = map_io::load(&write_map(
        &dir,
        "r",
        &raw,
        &p5(6, 1, 255, &[0, 19, 20, 65, 66, 101]),
    ))
    .unwrap();
    assert_eq!(picture(&r), ["FFUUOU"]);
    let raw_negated = yaml("n.pgm", "mode: raw\n").replace("negate: 0", "negate: 1");
    let n = map_io::load(&write_map(
        &dir,
        "n",
        &raw_negated,
        &p5(2, 1, 255, &[255, 155]),
    ))
    .unwrap();
    assert_eq!(picture(&n), ["FO"]);
}

#[test]
fn the_image_is_found_beside_the_yaml_or_at_an_absolute_path() {
    let dir = scratch("paths");
    fs::create_dir_all(dir.join("img")).unwrap();
    fs::write(dir.join("img/m.pgm"), p5(3, 2, 255, &SAMPLES)).unwrap();
    fs::write(dir.join("rel.yaml"), yaml("img/m.pgm", "")).unwrap();
    let abs = dir.join("img/m.pgm");
    fs::write(dir.join("abs.yaml"), yaml(abs.to_str().unwrap(), "")).unwrap();
    let a = map_io::load(&dir.join("rel.yaml")).unwrap();
    let b = map_io::load(&dir.join("abs.yaml")).unwrap();
    assert_eq!(a.grid, b.grid);
    // Missing: the error names the YAML line and the path tried.
    fs::write(dir.join("gone.yaml"), yaml("nope.pgm", "")).unwrap();
    let err = map_io::load(&dir.join("gone.yaml")).unwrap_err();
    assert!(matches!(err, MapError::ImageRead { .. }));
    let line = err.to_string();
    let want = format!(
        "{}:1:1: image {} cannot be read: ",
        dir.join("gone.yaml").display(),
        dir.join("nope.pgm").display()
    );
    assert!(line.starts_with(&want), "{line}");
}

#[test]
fn damaged_images_name_the_problem() {
    let dir = scratch("damaged");
    let load = |name: &str, image: &[u8]| {
        map_io::load(&write_map(
            &dir,
            name,
            &yaml(&format!("{name}.pgm"), ""),
            image,
        ))
    };
    let err = load("short", &p5(3, 2, 255, &SAMPLES[..5])).unwrap_err();
    assert!(
        matches!(
            &err,
            MapError::Image {
                problem: PgmError::Truncated {
                    got: 5,
                    expected: 6,
                    ..
                },
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().starts_with(&format!(
        "{}: truncated PGM data",
        dir.join("short.pgm").display()
    )));
    let mut long = p5(3, 2, 255, &SAMPLES);
    long.push(0);
    assert!(matches!(
        load("long", &long).unwrap_err(),
        MapError::Image {
            problem: PgmError::TrailingData { .. },
            ..
        }
    ));
    let png = b"\x89PNG\r\n\x1a\n";
    assert!(matches!(
        load("png", png).unwrap_err(),
        MapError::Image {
            problem: PgmError::BadMagic { .. },
            ..
        }
    ));
}

/// The paper's ground-truth map `name`, if it is there ([`test_support::paper_maps`]).
fn paper_map(name: &str) -> Option<MapFile> {
    test_support::paper_maps::yaml(name).map(|path| map_io::load(&path).unwrap())
}

#[test]
fn the_papers_maps_hold_the_references_cell_counts() {
    // Reference §6: E1 (the small house) 60 791 free, 14 712 occupied, 310 138 unknown; E2 (the
    // cafe) 66 328 free, 16 943 occupied, 302 370 unknown; 621 × 621 at 0.05 m from −15.525.
    for (name, free, occupied, unknown) in [
        ("small_house", 60_791, 14_712, 310_138),
        ("cafe", 66_328, 16_943, 302_370),
    ] {
        let Some(map) = paper_map(name) else { continue };
        let g = &map.grid;
        assert_eq!(
            (g.width(), g.height(), g.resolution()),
            (621, 621, 0.05),
            "{name}"
        );
        assert_eq!(g.origin(), [-15.525, -15.525], "{name}");
        let counts = g.counts();
        assert_eq!(
            (counts.free, counts.occupied, counts.unknown),
            (free, occupied, unknown),
            "{name}"
        );
    }
}
