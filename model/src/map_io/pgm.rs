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

use std::io::Read;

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
    #[error(
        "PGM file too long: {len} bytes of samples is more than the {limit} a plain (P2) \
         {width}×{height} image may take"
    )]
    TooLong {
        width: usize,
        height: usize,
        len: u64,
        limit: u64,
    },
    #[error("bad PGM pixel {index}: {problem}")]
    Pixel { index: usize, problem: String },
}

/// Most bytes a header may take, comments included. A reader reads at most this much (and one
/// byte more) before it knows the image's size; real map headers are well under 100 bytes.
pub const MAX_HEADER_BYTES: usize = 64 * 1024;

/// What a PGM header declares, and where its raster starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PgmHeader {
    /// P5 (binary) rather than P2 (plain text).
    pub binary: bool,
    pub width: usize,
    pub height: usize,
    pub maxval: u16,
    /// Bytes before the raster: for P5 up to and including the one whitespace byte after maxval,
    /// for P2 up to the end of the maxval token.
    pub len: usize,
}

impl PgmHeader {
    /// Parses the header at the start of `bytes`, checking that width × height is at most
    /// [`MAX_CELLS`] (the grid's own limit). `complete` says whether `bytes` is the whole file; if
    /// not, a header that runs to the end of `bytes` is an error rather than cut short.
    pub fn parse(bytes: &[u8], complete: bool) -> Result<Self, PgmError> {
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
        let mut header = Tokens {
            bytes,
            pos: 2,
            complete,
        };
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
        width
            .checked_mul(height)
            .filter(|&n| n <= MAX_CELLS)
            .ok_or_else(|| {
                PgmError::Header(format!(
                    "{width}×{height} pixels is more than the {MAX_CELLS} a map may have"
                ))
            })?;
        if binary {
            // Exactly one whitespace byte separates maxval from the raster.
            match header.bytes.get(header.pos) {
                Some(b) if b.is_ascii_whitespace() => header.pos += 1,
                _ => {
                    return Err(PgmError::Header(
                        "maxval must be followed by one whitespace byte".into(),
                    ));
                }
            }
        }
        Ok(Self {
            binary,
            width,
            height,
            maxval,
            len: header.pos,
        })
    }

    /// Pixels the header declares (at most [`MAX_CELLS`]).
    pub fn pixels(&self) -> usize {
        self.width * self.height
    }

    /// Bytes of one P5 sample: 1 when maxval < 256, else 2.
    fn sample_bytes(&self) -> usize {
        if self.maxval < 256 { 1 } else { 2 }
    }

    /// Most raster bytes (those after [`len`](Self::len)) the image may have: exactly
    /// pixels × sample bytes for P5. For P2, each sample's digits (as many as maxval's) plus two
    /// bytes of separator (a CRLF line end), at least 4 per sample, plus [`MAX_HEADER_BYTES`] for
    /// comments and padding: plain maps as written by map_saver, GIMP or Netpbm take at most
    /// digits + 1 per sample.
    pub fn max_raster_len(&self) -> u64 {
        let pixels = self.pixels() as u64;
        if self.binary {
            pixels * self.sample_bytes() as u64
        } else {
            let digits = u64::from(self.maxval.ilog10() + 1);
            pixels * (digits + 2).max(4) + MAX_HEADER_BYTES as u64
        }
    }

    /// Decodes the raster that follows this header.
    pub fn decode_raster(&self, raster: &[u8]) -> Result<Pgm, PgmError> {
        let (width, height, maxval) = (self.width, self.height, self.maxval);
        let expected = self.pixels();
        let samples = if self.binary {
            decode_binary(raster, width, height, expected, maxval)?
        } else {
            let mut tokens = Tokens {
                bytes: raster,
                pos: 0,
                complete: true,
            };
            decode_ascii(&mut tokens, width, height, expected, maxval)?
        };
        Ok(Pgm {
            width,
            height,
            maxval,
            samples,
        })
    }

    /// Checks a file of `len` bytes against this header without reading its raster: a P5 file must
    /// be exactly as long as its header says, a P2 file no longer than [`max_raster_len`]
    /// (Self::max_raster_len) allows. (A P2 file that is too short shows when it is decoded.)
    pub fn check_file_len(&self, len: u64) -> Result<(), PgmError> {
        let (width, height) = (self.width, self.height);
        let raster = len.saturating_sub(self.len as u64);
        let limit = self.max_raster_len();
        if self.binary && raster < limit {
            let got = (raster / self.sample_bytes() as u64) as usize;
            return Err(PgmError::Truncated {
                width,
                height,
                expected: self.pixels(),
                got,
            });
        }
        if raster > limit {
            return Err(self.too_long(raster));
        }
        Ok(())
    }

    fn too_long(&self, raster: u64) -> PgmError {
        let (width, height, expected) = (self.width, self.height, self.pixels());
        if self.binary {
            PgmError::TrailingData {
                width,
                height,
                expected,
            }
        } else {
            PgmError::TooLong {
                width,
                height,
                len: raster,
                limit: self.max_raster_len(),
            }
        }
    }
}

/// Why a PGM could not be read from a file or stream.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error(transparent)]
    Io(#[from] std::io::Error),
    #[error(transparent)]
    Pgm(#[from] PgmError),
}

impl Pgm {
    /// Decodes a P2 or P5 image.
    pub fn decode(bytes: &[u8]) -> Result<Self, PgmError> {
        let header = PgmHeader::parse(bytes, true)?;
        header.decode_raster(&bytes[header.len..])
    }

    /// Reads a P2 or P5 image from `reader`, which holds `len` bytes (a file's length from its
    /// metadata), reading no more than the header allows: first at most [`MAX_HEADER_BYTES`] + 1
    /// bytes for the header, whose size is checked, then `len` is checked against it
    /// ([`PgmHeader::check_file_len`]), then only the raster it declares is read (one byte more
    /// for P5, to see data past it). So a header declaring a huge image, or a file far longer than
    /// its header says, is refused after reading at most the header's bytes.
    pub fn read<R: Read>(reader: R, len: u64) -> Result<Self, ReadError> {
        let mut reader = reader;
        let mut prefix = Vec::new();
        reader
            .by_ref()
            .take(MAX_HEADER_BYTES as u64 + 1)
            .read_to_end(&mut prefix)?;
        let header = PgmHeader::parse(&prefix, prefix.len() <= MAX_HEADER_BYTES)?;
        header.check_file_len(len)?;
        let limit = header.max_raster_len();
        let mut raster = prefix.split_off(header.len);
        drop(prefix);
        let have = raster.len() as u64;
        if have <= limit {
            // The file's length has passed the check, so this reserves at most `limit` bytes.
            let expected = len.saturating_sub(header.len as u64).min(limit);
            raster.reserve_exact((expected.saturating_sub(have) + 1) as usize);
            reader.take(limit + 1 - have).read_to_end(&mut raster)?;
        }
        if raster.len() as u64 > limit {
            return Err(header.too_long(raster.len() as u64).into());
        }
        Ok(header.decode_raster(&raster)?)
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
    /// Whether `bytes` is all there is; if not, reaching its end means the header is too long.
    complete: bool,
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
        let token = self.next_token();
        // A token that reaches the end of a prefix may go on past it.
        if !self.complete && self.pos >= self.bytes.len() {
            return Err(PgmError::Header(format!(
                "the header does not end within its first {MAX_HEADER_BYTES} bytes"
            )));
        }
        let token =
            token.ok_or_else(|| PgmError::Header(format!("the file ends before the {what}")))?;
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
