//! Map images are read header first (issue 18 item 5): a header declaring too many pixels, a file
//! far longer or shorter than its header says, or an image that is not a regular file is refused
//! without reading what follows the header.

use std::fs;
use std::io::{self, Read};
use std::path::{Path, PathBuf};

use model::grid::MAX_CELLS;
use model::map_io::pgm::MAX_HEADER_BYTES;
use model::map_io::{self, MapError, Pgm, PgmError, ReadError};
use model::world::World;

/// A fresh directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("map_io_limits")
        .join(test);
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn yaml(image: &str) -> String {
    format!(
        "image: {image}\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n\
         occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
}

/// Writes `name.yaml` naming `image` and returns its path.
fn write_yaml(dir: &Path, name: &str, image: &str) -> PathBuf {
    let path = dir.join(format!("{name}.yaml"));
    fs::write(&path, yaml(image)).unwrap();
    path
}

/// A reader that counts the bytes taken from it.
struct Counting<R> {
    inner: R,
    taken: u64,
}

impl<R: Read> Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.taken += n as u64;
        Ok(n)
    }
}

/// Reads `header` followed by endless zero bytes, claiming a length of `len`; returns the result
/// and how many bytes were taken.
fn read_endless(header: &[u8], len: u64) -> (Result<Pgm, ReadError>, u64) {
    let mut reader = Counting {
        inner: io::Cursor::new(header.to_vec()).chain(io::repeat(0)),
        taken: 0,
    };
    let result = Pgm::read(&mut reader, len);
    (result, reader.taken)
}

fn pgm_problem(result: Result<Pgm, ReadError>) -> PgmError {
    match result {
        Err(ReadError::Pgm(problem)) => problem,
        other => panic!("expected a PGM problem, got {other:?}"),
    }
}

#[test]
fn a_header_declaring_100000_squared_pixels_is_refused_before_its_body() {
    let header = b"P5\n# huge\n100000 100000\n255\n";
    let (result, taken) = read_endless(header, header.len() as u64 + 10_000_000_000);
    let problem = pgm_problem(result);
    assert!(
        matches!(&problem, PgmError::Header(m)
            if m.contains(&format!("100000×100000 pixels is more than the {MAX_CELLS}"))),
        "{problem}"
    );
    assert!(taken <= MAX_HEADER_BYTES as u64 + 1, "read {taken} bytes");

    // The same from a file on disk: header plus 1 MB of body.
    let dir = scratch("huge");
    let mut image = header.to_vec();
    image.resize(header.len() + 1_000_000, 0);
    fs::write(dir.join("huge.pgm"), &image).unwrap();
    let err = map_io::load(&write_yaml(&dir, "huge", "huge.pgm")).unwrap_err();
    assert!(
        matches!(&err, MapError::Image { problem: PgmError::Header(m), .. }
            if m.contains("is more than the")),
        "{err}"
    );
}

#[test]
fn an_image_at_dev_zero_is_refused_as_not_a_regular_file() {
    let zero = Path::new("/dev/zero");
    if !zero.exists() {
        eprintln!("skipped: no /dev/zero");
        return;
    }
    let dir = scratch("dev_zero");
    let path = write_yaml(&dir, "zero", "/dev/zero");
    match map_io::load(&path).unwrap_err() {
        MapError::ImageRead { image, source, .. } => {
            assert_eq!(image, "/dev/zero");
            assert_eq!(source.kind(), io::ErrorKind::InvalidInput);
            assert!(
                source.to_string().contains("not a regular file"),
                "{source}"
            );
        }
        other => panic!("expected ImageRead, got {other}"),
    }
    // A world's YAML goes the same way.
    let err = World::load_path(&path).unwrap_err().to_string();
    assert!(
        err.contains("image /dev/zero cannot be read: not a regular file"),
        "{err}"
    );
}

#[test]
fn an_image_that_is_a_directory_is_refused_as_not_a_regular_file() {
    let dir = scratch("directory");
    fs::create_dir(dir.join("d.pgm")).unwrap();
    let err = map_io::load(&write_yaml(&dir, "d", "d.pgm")).unwrap_err();
    assert!(
        matches!(&err, MapError::ImageRead { source, .. }
            if source.kind() == io::ErrorKind::InvalidInput),
        "{err}"
    );
    assert!(
        err.to_string()
            .contains("not a regular file (it is a directory)"),
        "{err}"
    );
}

#[test]
fn a_p5_file_longer_or_shorter_than_its_header_says_is_refused_by_its_length() {
    let header = b"P5\n4 4\n255\n";
    let exact = header.len() as u64 + 16;
    // Longer: refused as trailing data without reading the raster.
    let (result, taken) = read_endless(header, exact + 1_000_000_000);
    assert!(
        matches!(
            pgm_problem(result),
            PgmError::TrailingData { expected: 16, .. }
        ),
        "longer"
    );
    assert!(taken <= MAX_HEADER_BYTES as u64 + 1, "read {taken} bytes");
    // Shorter.
    let (result, _) = read_endless(header, exact - 3);
    assert!(matches!(
        pgm_problem(result),
        PgmError::Truncated {
            expected: 16,
            got: 13,
            ..
        }
    ));
    // Exact: read.
    let mut image = header.to_vec();
    image.resize(exact as usize, 9);
    assert_eq!(Pgm::read(image.as_slice(), exact).unwrap().samples, [9; 16]);
    // A stream that goes on past the length it was said to have is refused as trailing data.
    let (result, _) = read_endless(header, exact);
    assert!(matches!(pgm_problem(result), PgmError::TrailingData { .. }));
}

#[test]
fn a_16_bit_p5_needs_two_bytes_a_pixel() {
    let mut image = b"P5 3 1 65535\n".to_vec();
    image.extend([1, 2, 3, 4, 5, 6]);
    let samples = Pgm::read(image.as_slice(), image.len() as u64)
        .unwrap()
        .samples;
    assert_eq!(samples, [0x0102, 0x0304, 0x0506]);
    let (result, _) = read_endless(&image[..13], 13 + 3);
    assert!(matches!(
        pgm_problem(result),
        PgmError::Truncated { got: 1, .. }
    ));
}

#[test]
fn a_p2_file_far_longer_than_its_pixels_can_take_is_refused() {
    let header = b"P2\n10 10\n255\n";
    let (result, taken) = read_endless(header, 50_000_000);
    match pgm_problem(result) {
        PgmError::TooLong { len, limit, .. } => {
            // A P2 raster starts after the maxval token, so it takes the line break.
            assert_eq!(len, 50_000_000 - (header.len() as u64 - 1));
            assert_eq!(limit, 100 * 5 + MAX_HEADER_BYTES as u64);
        }
        other => panic!("expected TooLong, got {other}"),
    }
    assert!(taken <= MAX_HEADER_BYTES as u64 + 1, "read {taken} bytes");
    // A stream longer than its stated length is cut at the limit, not read to its end.
    let (result, taken) = read_endless(header, 100);
    assert!(matches!(pgm_problem(result), PgmError::TooLong { .. }));
    assert!(
        taken <= 100 * 5 + 2 * MAX_HEADER_BYTES as u64 + 2,
        "read {taken} bytes"
    );
}

#[test]
fn a_header_longer_than_the_limit_is_refused_and_one_within_it_is_read() {
    let comment = "#".repeat(MAX_HEADER_BYTES);
    let long = format!("P5\n{comment}\n1 1\n255\n\x07");
    let (result, taken) = read_endless(long.as_bytes(), long.len() as u64);
    let problem = pgm_problem(result);
    assert!(
        matches!(&problem, PgmError::Header(m) if m.contains("does not end within")),
        "{problem}"
    );
    assert!(taken <= MAX_HEADER_BYTES as u64 + 1);

    // A width cut by the end of the prefix is not taken for a shorter one.
    let mut cut = format!("P5\n#{}\n", " ".repeat(MAX_HEADER_BYTES - 8)).into_bytes();
    cut.extend(b"123456 1\n255\n");
    assert!(cut.len() > MAX_HEADER_BYTES + 1);
    let (result, _) = read_endless(&cut, cut.len() as u64 + 123_456);
    let problem = pgm_problem(result);
    assert!(
        matches!(&problem, PgmError::Header(m) if m.contains("does not end within")),
        "{problem}"
    );

    let comment = "#".repeat(MAX_HEADER_BYTES - 100);
    let within = format!("P5\n{comment}\n1 1\n255\n\x07");
    let img = Pgm::read(within.as_bytes(), within.len() as u64).unwrap();
    assert_eq!(img.samples, [7]);
}

#[test]
fn files_read_header_first_decode_as_bytes_do() {
    // Larger than the header prefix, so the raster is read in two parts.
    let (width, height) = (300, 400);
    let samples: Vec<u16> = (0..width * height).map(|i| (i * 7 % 256) as u16).collect();
    let img = Pgm {
        width,
        height,
        maxval: 255,
        samples: samples.clone(),
    };
    let p5 = img.encode_p5("made by a test");
    let text: Vec<String> = samples.iter().map(u16::to_string).collect();
    let p2 = format!("P2\n# c\n{width} {height}\n255\n{}\n", text.join("\n")).into_bytes();
    let wide = Pgm {
        maxval: 65535,
        samples: samples.iter().map(|s| s * 257).collect(),
        ..img.clone()
    };
    let p5_16 = wide.encode_p5("");
    for bytes in [&p5, &p2, &p5_16] {
        assert!(bytes.len() > MAX_HEADER_BYTES);
        let read = Pgm::read(bytes.as_slice(), bytes.len() as u64).unwrap();
        assert_eq!(read, Pgm::decode(bytes).unwrap());
    }
    assert_eq!(Pgm::read(p5.as_slice(), p5.len() as u64).unwrap(), img);
    assert_eq!(
        Pgm::read(p5_16.as_slice(), p5_16.len() as u64).unwrap(),
        wide
    );

    // And through a YAML on disk, alike for P2 and P5.
    let dir = scratch("alike");
    fs::write(dir.join("a.pgm"), &p5).unwrap();
    fs::write(dir.join("b.pgm"), &p2).unwrap();
    let a = map_io::load(&write_yaml(&dir, "a", "a.pgm")).unwrap();
    let b = map_io::load(&write_yaml(&dir, "b", "b.pgm")).unwrap();
    assert_eq!(a.grid, b.grid);
    assert_eq!((a.grid.width(), a.grid.height()), (width, height));
}

#[test]
fn damaged_files_give_the_errors_their_bytes_give() {
    let cases: [&[u8]; 8] = [
        b"P6\n1 1\n255\n\0\0\0",
        b"",
        b"P5",
        b"P5\n1 1\n255",
        b"P5\n2 2\n255\n\x01\x02\x03",
        b"P5\n1 1\n255\n\x01\x02",
        b"P2 2 1 255 1 x",
        b"P2 1 1 255 1 2",
    ];
    for bytes in cases {
        let from_bytes = Pgm::decode(bytes).unwrap_err();
        let from_reader = pgm_problem(Pgm::read(bytes, bytes.len() as u64));
        assert_eq!(
            from_reader,
            from_bytes,
            "{:?}",
            String::from_utf8_lossy(bytes)
        );
    }
}
