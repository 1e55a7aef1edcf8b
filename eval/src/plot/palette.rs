//! The fixed series colours shared by the map image and the line charts.
//!
//! Tableau 10 (matplotlib's default cycle): ten hues chosen to stay distinguishable from one
//! another, also for the common forms of colour blindness, and on white. A fixed table rather than
//! a generated one so that series `i` has the same colour in every picture of a run and of a report.

/// An sRGB colour, 8 bits per channel.
pub type Rgb = [u8; 3];

/// The palette, in the order series take it.
pub const PALETTE: [Rgb; 10] = [
    [31, 119, 180],  // blue
    [255, 127, 14],  // orange
    [44, 160, 44],   // green
    [214, 39, 40],   // red
    [148, 103, 189], // purple
    [140, 86, 75],   // brown
    [227, 119, 194], // pink
    [127, 127, 127], // grey
    [188, 189, 34],  // olive
    [23, 190, 207],  // cyan
];

pub const BLUE: Rgb = PALETTE[0];
pub const ORANGE: Rgb = PALETTE[1];
pub const GREEN: Rgb = PALETTE[2];
pub const RED: Rgb = PALETTE[3];

/// Colour of series `index`; past the tenth the palette repeats rather than failing, since a
/// chart with more series is still worth drawing.
pub fn series_colour(index: usize) -> Rgb {
    PALETTE[index % PALETTE.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_distinct_and_wrap() {
        for (i, a) in PALETTE.iter().enumerate() {
            for b in &PALETTE[i + 1..] {
                assert_ne!(a, b);
            }
        }
        assert_eq!(series_colour(3), RED);
        assert_eq!(series_colour(10), series_colour(0));
        assert_eq!(series_colour(usize::MAX), PALETTE[usize::MAX % 10]);
    }
}
