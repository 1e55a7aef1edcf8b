//! PGM images (Netpbm graymaps): decoding P2 (ASCII) and P5 (binary), encoding P5.
//!
//! Written here rather than taken from an image crate: the format is a short header and a raster,
//! map_server needs only these two variants, and strict checks (exact pixel count, samples within
//! maxval) matter more for map files than breadth. Decoding follows the Netpbm specification: the
//! magic, then width, height and maxval as decimal numbers separated by whitespace, with `#`
//! comments to the end of a line; after maxval exactly one whitespace byte, then the raster. P5
//! samples are one byte when maxval < 256 and two bytes big-endian otherwise. P2 samples are
//! decimal numbers separated by whitespace (comments are tolerated between them too). One image per
//! file: data past the last pixel is an error, as is a raster too short for width × height.

use crate::grid::MAX_CELLS;

/// A decoded graymap: `samples` row-major, row 0 at the top of the image.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pgm {
    pub width: usize,
    pub height: usize,
    pub maxval: u16,
    pub samples: Vec<u16>,
}

/// Why bytes are not a usable PGM image. `Display` is one line.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PgmError {
    #[error("bad magic {found:?}: not a PGM image (expected P2 or P5)")]
    BadMagic { found: String },
    #[error("bad PGM header: {0}")]
    Header(String),
    #[error(
        "truncated PGM data: {got} of the {expected} pixels a {width}×{height} image needs \
         (fewer pixels than width×height)"
    )]
    Truncated {
        width: usize,
        height: usize,
        expected: usize,
        got: usize,
    },
    #[error(
        "PGM size mismatch: data continues after the {expected} pixels of a {width}×{height} \
         image (more pixels than width×height)"
    )]
    TrailingData {
        width: usize,
        height: usize,
        expected: usize,
    },
    #[error("bad PGM pixel {index}: {problem}")]
    Pixel { index: usize, problem: String },
}

impl Pgm {
    /// Decodes a P2 or P5 image.
    pub fn decode(bytes: &[u8]) -> Result<Self, PgmError> {
        let magic = bytes.get(..2).unwrap_or(bytes);
        let binary = match magic {
            b"P5" => true,
            b"P2" => false,
            _ => {
                return Err(PgmError::BadMagic {
                    found: String::from_utf8_lossy(magic).into_owned(),
                });
            }
        };
        let mut header = Tokens { bytes, pos: 2 };
        if !header.at_whitespace_or_comment() {
            return Err(PgmError::Header("no whitespace after the magic".into()));
        }
        let width = header.dimension("width")?;
        let height = header.dimension("height")?;
        let maxval = header.number("maxval")?;
        if !(1..=65535).contains(&maxval) {
            return Err(PgmError::Header(format!(
                "maxval must be in 1..=65535, got {maxval}"
            )));
        }
        let maxval = maxval as u16;
        let expected = width
            .checked_mul(height)
            .filter(|&n| n <= MAX_CELLS)
            .ok_or_else(|| {
                PgmError::Header(format!(
                    "{width}×{height} pixels is more than the {MAX_CELLS} a map may have"
                ))
            })?;
        let samples = if binary {
            // Exactly one whitespace byte separates maxval from the raster.
            match header.bytes.get(header.pos) {
                Some(b) if b.is_ascii_whitespace() => header.pos += 1,
                _ => {
                    return Err(PgmError::Header(
                        "maxval must be followed by one whitespace byte".into(),
                    ));
                }
            }
            decode_binary(&bytes[header.pos..], width, height, expected, maxval)?
        } else {
            decode_ascii(&mut header, width, height, expected, maxval)?
        };
        Ok(Self {
            width,
            height,
            maxval,
            samples,
        })
    }

    /// Encodes a P5 image with one comment line (line breaks in it become spaces).
    pub fn encode_p5(&self, comment: &str) -> Vec<u8> {
        let comment = comment.replace(['\n', '\r'], " ");
        let mut out = format!(
            "P5\n# {comment}\n{} {}\n{}\n",
            self.width, self.height, self.maxval
        )
        .into_bytes();
        if self.maxval < 256 {
            out.extend(self.samples.iter().map(|&s| s as u8));
        } else {
            out.extend(self.samples.iter().flat_map(|&s| s.to_be_bytes()));
        }
        out
    }
}

fn decode_binary(
    raster: &[u8],
    width: usize,
    height: usize,
    expected: usize,
    maxval: u16,
) -> Result<Vec<u16>, PgmError> {
    let per = if maxval < 256 { 1 } else { 2 };
    let need = expected * per;
    if raster.len() < need {
        return Err(PgmError::Truncated {
            width,
            height,
            expected,
            got: raster.len() / per,
        });
    }
    if raster.len() > need {
        return Err(PgmError::TrailingData {
            width,
            height,
            expected,
        });
    }
    let samples: Vec<u16> = if per == 1 {
        raster.iter().map(|&b| u16::from(b)).collect()
    } else {
        raster
            .chunks_exact(2)
            .map(|pair| u16::from_be_bytes([pair[0], pair[1]]))
            .collect()
    };
    check_maxval(&samples, maxval)?;
    Ok(samples)
}

fn decode_ascii(
    tokens: &mut Tokens<'_>,
    width: usize,
    height: usize,
    expected: usize,
    maxval: u16,
) -> Result<Vec<u16>, PgmError> {
    let mut samples = Vec::with_capacity(expected.min(tokens.bytes.len() / 2 + 1));
    while let Some(token) = tokens.next_token() {
        let index = samples.len();
        if index == expected {
            return Err(PgmError::TrailingData {
                width,
                height,
                expected,
            });
        }
        let value = parse_decimal(token)
            .filter(|&v| v <= 65535)
            .ok_or_else(|| PgmError::Pixel {
                index,
                problem: format!("{:?} is not a sample value", String::from_utf8_lossy(token)),
            })?;
        samples.push(value as u16);
    }
    if samples.len() < expected {
        return Err(PgmError::Truncated {
            width,
            height,
            expected,
            got: samples.len(),
        });
    }
    check_maxval(&samples, maxval)?;
    Ok(samples)
}

fn check_maxval(samples: &[u16], maxval: u16) -> Result<(), PgmError> {
    match samples.iter().position(|&s| s > maxval) {
        Some(index) => Err(PgmError::Pixel {
            index,
            problem: format!("{} is above maxval {maxval}", samples[index]),
        }),
        None => Ok(()),
    }
}

/// A decimal number of at most 9 digits (no sign), or `None`.
fn parse_decimal(token: &[u8]) -> Option<u64> {
    if token.is_empty() || token.len() > 9 || !token.iter().all(u8::is_ascii_digit) {
        return None;
    }
    Some(
        token
            .iter()
            .fold(0u64, |n, &d| n * 10 + u64::from(d - b'0')),
    )
}

/// Whitespace-separated tokens with `#` comments skipped.
struct Tokens<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Tokens<'a> {
    fn at_whitespace_or_comment(&self) -> bool {
        self.bytes
            .get(self.pos)
            .is_some_and(|&b| b.is_ascii_whitespace() || b == b'#')
    }

    fn next_token(&mut self) -> Option<&'a [u8]> {
        loop {
            match self.bytes.get(self.pos)? {
                b if b.is_ascii_whitespace() => self.pos += 1,
                b'#' => {
                    while self
                        .bytes
                        .get(self.pos)
                        .is_some_and(|&b| b != b'\n' && b != b'\r')
                    {
                        self.pos += 1;
                    }
                }
                _ => break,
            }
        }
        let start = self.pos;
        while self
            .bytes
            .get(self.pos)
            .is_some_and(|&b| !b.is_ascii_whitespace() && b != b'#')
        {
            self.pos += 1;
        }
        Some(&self.bytes[start..self.pos])
    }

    fn number(&mut self, what: &str) -> Result<u64, PgmError> {
        let token = self
            .next_token()
            .ok_or_else(|| PgmError::Header(format!("the file ends before the {what}")))?;
        parse_decimal(token).ok_or_else(|| {
            PgmError::Header(format!(
                "{what} {:?} is not a positive decimal number",
                String::from_utf8_lossy(token)
            ))
        })
    }

    fn dimension(&mut self, what: &str) -> Result<usize, PgmError> {
        match self.number(what)? {
            0 => Err(PgmError::Header(format!("{what} must be > 0"))),
            n => Ok(n as usize),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p2_and_p5_decode_alike_with_comments_anywhere_in_the_header() {
        let p2 = b"P2\n# made by hand\n3 2 # size\n255\n0 128 255\n 1 2\n3\n";
        let mut p5 = b"P5 #c\n3\n2\n255\n".to_vec();
        p5.extend([0, 128, 255, 1, 2, 3]);
        let a = Pgm::decode(p2).unwrap();
        let b = Pgm::decode(&p5).unwrap();
        assert_eq!(a, b);
        assert_eq!((a.width, a.height, a.maxval), (3, 2, 255));
        assert_eq!(a.samples, [0, 128, 255, 1, 2, 3]);
    }

    #[test]
    fn sixteen_bit_samples_are_big_endian() {
        let mut p5 = b"P5\n2 1\n65535\n".to_vec();
        p5.extend([0x12, 0x34, 0xff, 0xff]);
        let img = Pgm::decode(&p5).unwrap();
        assert_eq!(img.samples, [0x1234, 0xffff]);
        assert_eq!(Pgm::decode(&img.encode_p5("x")).unwrap(), img);
        let p2 = Pgm::decode(b"P2 2 1 65535 4660 65535").unwrap();
        assert_eq!(p2, img);
    }

    #[test]
    fn encoding_round_trips() {
        let img = Pgm {
            width: 2,
            height: 2,
            maxval: 255,
            samples: vec![0, 205, 254, 255],
        };
        let bytes = img.encode_p5("line\nbreak");
        assert!(bytes.starts_with(b"P5\n# line break\n2 2\n255\n"));
        assert_eq!(Pgm::decode(&bytes).unwrap(), img);
    }

    #[test]
    fn damaged_images_are_errors() {
        let err = |bytes: &[u8]| Pgm::decode(bytes).unwrap_err();
        assert!(matches!(
            err(b"P6\n1 1\n255\n\0\0\0"),
            PgmError::BadMagic { .. }
        ));
        assert!(matches!(err(b""), PgmError::BadMagic { .. }));
        assert!(matches!(err(b"P5"), PgmError::Header(_)));
        assert!(matches!(err(b"P51 1 255 x"), PgmError::Header(_)));
        assert!(matches!(err(b"P5\n0 1\n255\n"), PgmError::Header(_)));
        assert!(matches!(err(b"P5\n-1 1\n255\n"), PgmError::Header(_)));
        assert!(matches!(err(b"P5\n1 1\n0\n"), PgmError::Header(_)));
        assert!(matches!(err(b"P5\n1 1\n65536\n"), PgmError::Header(_)));
        assert!(matches!(err(b"P5\n1 1\n255"), PgmError::Header(_)));
        assert!(matches!(
            err(b"P5\n99999 99999\n255\n"),
            PgmError::Header(_)
        ));
        assert!(matches!(
            err(b"P5\n2 2\n255\n\x01\x02\x03"),
            PgmError::Truncated {
                got: 3,
                expected: 4,
                ..
            }
        ));
        assert!(matches!(
            err(b"P5\n1 1\n255\n\x01\x02"),
            PgmError::TrailingData { .. }
        ));
        assert!(matches!(
            err(b"P5\n1 1\n65535\n\x01"),
            PgmError::Truncated { got: 0, .. }
        ));
        assert!(matches!(
            err(b"P2 2 1 255 1"),
            PgmError::Truncated { got: 1, .. }
        ));
        assert!(matches!(
            err(b"P2 1 1 255 1 2"),
            PgmError::TrailingData { .. }
        ));
        assert!(matches!(
            err(b"P2 2 1 255 1 x"),
            PgmError::Pixel { index: 1, .. }
        ));
        assert!(matches!(
            err(b"P2 2 1 100 1 101"),
            PgmError::Pixel { index: 1, .. }
        ));
        assert!(matches!(
            err(b"P5\n1 1\n100\n\xff"),
            PgmError::Pixel { index: 0, .. }
        ));
    }
}
