//! Occupancy grids: a rectangle of free, occupied or unknown cells placed in the world frame.
//!
//! Conventions, shared by map I/O, ray casting and every node:
//! - Cell `(x, y)` covers `[ox + x·r, ox + (x+1)·r) × [oy + y·r, oy + (y+1)·r)` for origin
//!   `(ox, oy)` (the lower-left corner of cell `(0, 0)`, as in a map_server YAML) and resolution `r`.
//! - Cells are stored row-major with row 0 at the bottom (smallest y): the world's orientation,
//!   not the image's (a PGM's first row is the map's top row; map I/O flips it).
//! - A world coordinate within [`SNAP_CELLS`] of a grid line counts as lying on it, so that
//!   decimal coordinates such as 0.15 at 0.05 m resolution land on the line they name; a point on a
//!   line belongs to the cell above / to the right of it.
//! - Points are plain `[f64; 2]` in metres (x, y), so glam and nalgebra callers convert at the edge.

use thiserror::Error;

/// Tolerance, in cells, within which a coordinate counts as lying on a grid line
/// (5·10⁻¹¹ m at 0.05 m): far below any physical meaning, far above rounding error.
pub const SNAP_CELLS: f64 = 1e-9;

/// Largest number of cells a grid may have (a 16 384 × 16 384 map), so that a bad header cannot
/// ask for gigabytes.
pub const MAX_CELLS: usize = 1 << 28;

/// What a cell holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Cell {
    Free = 0,
    Occupied = 1,
    Unknown = 2,
}

/// A cell's column (`x`) and row (`y`, 0 at the bottom).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct CellIndex {
    pub x: usize,
    pub y: usize,
}

impl CellIndex {
    pub const fn new(x: usize, y: usize) -> Self {
        Self { x, y }
    }
}

/// How many cells of each kind a grid holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CellCounts {
    pub free: usize,
    pub occupied: usize,
    pub unknown: usize,
}

impl CellCounts {
    pub fn total(&self) -> usize {
        self.free + self.occupied + self.unknown
    }
}

/// Why a grid could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GridError {
    #[error("resolution must be finite and > 0, got {0}")]
    Resolution(f64),
    #[error("origin must be finite, got ({0}, {1})")]
    Origin(f64, f64),
    #[error("a grid needs at least one cell, got {width}×{height}")]
    Empty { width: usize, height: usize },
    #[error("{width}×{height} cells is more than the {MAX_CELLS} a grid may have")]
    TooLarge { width: usize, height: usize },
    #[error("{got} cells given for a {width}×{height} grid")]
    CellCount {
        width: usize,
        height: usize,
        got: usize,
    },
}

/// A rectangle of cells at a fixed resolution, placed by the world position of its lower-left corner.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    width: usize,
    height: usize,
    resolution: f64,
    origin: [f64; 2],
    cells: Vec<Cell>,
}

impl OccupancyGrid {
    /// A `width` × `height` grid with every cell set to `fill`.
    pub fn new(
        width: usize,
        height: usize,
        resolution: f64,
        origin: [f64; 2],
        fill: Cell,
    ) -> Result<Self, GridError> {
        let len = checked_len(width, height, resolution, origin)?;
        Ok(Self {
            width,
            height,
            resolution,
            origin,
            cells: vec![fill; len],
        })
    }

    /// A grid from its cells, row-major with row 0 at the bottom.
    pub fn from_cells(
        width: usize,
        height: usize,
        resolution: f64,
        origin: [f64; 2],
        cells: Vec<Cell>,
    ) -> Result<Self, GridError> {
        let len = checked_len(width, height, resolution, origin)?;
        if cells.len() != len {
            return Err(GridError::CellCount {
                width,
                height,
                got: cells.len(),
            });
        }
        Ok(Self {
            width,
            height,
            resolution,
            origin,
            cells,
        })
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    /// Edge length of a cell, m.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// World position of the lower-left corner of cell (0, 0), m.
    pub fn origin(&self) -> [f64; 2] {
        self.origin
    }

    /// Width and height of the mapped rectangle, m.
    pub fn size_m(&self) -> [f64; 2] {
        [
            self.width as f64 * self.resolution,
            self.height as f64 * self.resolution,
        ]
    }

    /// Area of one cell, m².
    pub fn cell_area(&self) -> f64 {
        self.resolution * self.resolution
    }

    /// All cells, row-major, row 0 at the bottom.
    pub fn cells(&self) -> &[Cell] {
        &self.cells
    }

    /// The cell at `index`, or `None` outside the grid.
    pub fn get(&self, index: CellIndex) -> Option<Cell> {
        self.contains(index)
            .then(|| self.cells[index.y * self.width + index.x])
    }

    /// Sets the cell at `index`; returns false (and changes nothing) outside the grid.
    pub fn set(&mut self, index: CellIndex, cell: Cell) -> bool {
        if !self.contains(index) {
            return false;
        }
        self.cells[index.y * self.width + index.x] = cell;
        true
    }

    pub fn contains(&self, index: CellIndex) -> bool {
        index.x < self.width && index.y < self.height
    }

    /// The cell at signed indices; everything outside the grid is [`Cell::Unknown`].
    pub(crate) fn get_signed(&self, x: i64, y: i64) -> Cell {
        if x < 0 || y < 0 || x as u64 >= self.width as u64 || y as u64 >= self.height as u64 {
            return Cell::Unknown;
        }
        self.cells[y as usize * self.width + x as usize]
    }

    /// A world point in continuous cell coordinates (cell (i, j) spans [i, i+1) × [j, j+1)),
    /// snapped onto a grid line when within [`SNAP_CELLS`] of it.
    pub fn to_cell_coords(&self, point: [f64; 2]) -> [f64; 2] {
        [
            snap((point[0] - self.origin[0]) / self.resolution),
            snap((point[1] - self.origin[1]) / self.resolution),
        ]
    }

    /// The cell containing a world point, or `None` outside the grid (or for a non-finite point).
    pub fn cell_of(&self, point: [f64; 2]) -> Option<CellIndex> {
        let [u, v] = self.to_cell_coords(point);
        if !(u >= 0.0 && v >= 0.0 && u < self.width as f64 && v < self.height as f64) {
            return None;
        }
        Some(CellIndex::new(u as usize, v as usize))
    }

    /// What the world holds at a point: its cell, or [`Cell::Unknown`] outside the grid.
    pub fn cell_at(&self, point: [f64; 2]) -> Cell {
        self.cell_of(point)
            .and_then(|index| self.get(index))
            .unwrap_or(Cell::Unknown)
    }

    /// World position of a cell's centre.
    pub fn cell_center(&self, index: CellIndex) -> [f64; 2] {
        [
            self.origin[0] + (index.x as f64 + 0.5) * self.resolution,
            self.origin[1] + (index.y as f64 + 0.5) * self.resolution,
        ]
    }

    /// World positions of a cell's lower-left and upper-right corners.
    pub fn cell_bounds(&self, index: CellIndex) -> [[f64; 2]; 2] {
        let r = self.resolution;
        let [ox, oy] = self.origin;
        [
            [ox + index.x as f64 * r, oy + index.y as f64 * r],
            [ox + (index.x + 1) as f64 * r, oy + (index.y + 1) as f64 * r],
        ]
    }

    /// How many free, occupied and unknown cells the grid holds.
    pub fn counts(&self) -> CellCounts {
        let mut counts = CellCounts::default();
        for cell in &self.cells {
            match cell {
                Cell::Free => counts.free += 1,
                Cell::Occupied => counts.occupied += 1,
                Cell::Unknown => counts.unknown += 1,
            }
        }
        counts
    }

    /// Free, occupied and unknown area, m².
    pub fn areas_m2(&self) -> [f64; 3] {
        let counts = self.counts();
        let a = self.cell_area();
        [
            counts.free as f64 * a,
            counts.occupied as f64 * a,
            counts.unknown as f64 * a,
        ]
    }
}

/// `u` moved onto the nearest integer when within [`SNAP_CELLS`] of it.
pub(crate) fn snap(u: f64) -> f64 {
    let r = u.round();
    if (u - r).abs() <= SNAP_CELLS { r } else { u }
}

fn checked_len(
    width: usize,
    height: usize,
    resolution: f64,
    origin: [f64; 2],
) -> Result<usize, GridError> {
    if !(resolution.is_finite() && resolution > 0.0) {
        return Err(GridError::Resolution(resolution));
    }
    if !(origin[0].is_finite() && origin[1].is_finite()) {
        return Err(GridError::Origin(origin[0], origin[1]));
    }
    if width == 0 || height == 0 {
        return Err(GridError::Empty { width, height });
    }
    match width.checked_mul(height) {
        Some(len) if len <= MAX_CELLS => Ok(len),
        _ => Err(GridError::TooLarge { width, height }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> OccupancyGrid {
        OccupancyGrid::new(4, 3, 0.05, [-1.0, 2.0], Cell::Free).unwrap()
    }

    #[test]
    fn world_and_cell_coordinates_agree() {
        let g = grid();
        assert_eq!(g.cell_of([-1.0, 2.0]), Some(CellIndex::new(0, 0)));
        // 0.15 m from the origin is on the line between cells 2 and 3, and belongs to cell 3.
        assert_eq!(g.cell_of([-0.85, 2.0]), Some(CellIndex::new(3, 0)));
        assert_eq!(g.cell_of([-0.8500001, 2.1499]), Some(CellIndex::new(2, 2)));
        assert_eq!(g.cell_of([-0.8, 2.0]), None);
        assert_eq!(g.cell_of([-1.0, 2.15]), None);
        assert_eq!(g.cell_of([-1.0000001, 2.0]), None);
        assert_eq!(g.cell_of([f64::NAN, 2.0]), None);
        let c = g.cell_center(CellIndex::new(1, 2));
        assert!((c[0] - -0.925).abs() < 1e-12 && (c[1] - 2.125).abs() < 1e-12);
        assert_eq!(g.cell_of(c), Some(CellIndex::new(1, 2)));
        let [lo, hi] = g.cell_bounds(CellIndex::new(1, 2));
        assert!((lo[0] - -0.95).abs() < 1e-12 && (hi[1] - 2.15).abs() < 1e-12);
        assert_eq!(g.size_m(), [4.0 * 0.05, 3.0 * 0.05]);
    }

    #[test]
    fn cells_are_row_major_from_the_bottom_and_counted() {
        let mut g = grid();
        assert!(g.set(CellIndex::new(3, 0), Cell::Occupied));
        assert!(g.set(CellIndex::new(0, 2), Cell::Unknown));
        assert!(!g.set(CellIndex::new(4, 0), Cell::Occupied));
        assert_eq!(g.cells()[3], Cell::Occupied);
        assert_eq!(g.cells()[8], Cell::Unknown);
        assert_eq!(g.get(CellIndex::new(0, 3)), None);
        assert_eq!(g.get_signed(-1, 0), Cell::Unknown);
        assert_eq!(g.get_signed(3, 0), Cell::Occupied);
        assert_eq!(g.cell_at([100.0, 0.0]), Cell::Unknown);
        let counts = g.counts();
        assert_eq!((counts.free, counts.occupied, counts.unknown), (10, 1, 1));
        let [free, occ, _] = g.areas_m2();
        assert!((free - 10.0 * 0.0025).abs() < 1e-15 && (occ - 0.0025).abs() < 1e-15);
    }

    #[test]
    fn bad_shapes_are_errors() {
        let bad = |w, h, r, o: [f64; 2]| OccupancyGrid::new(w, h, r, o, Cell::Free).unwrap_err();
        assert_eq!(bad(1, 1, 0.0, [0.0; 2]), GridError::Resolution(0.0));
        assert!(matches!(
            bad(1, 1, f64::NAN, [0.0; 2]),
            GridError::Resolution(_)
        ));
        assert!(matches!(
            bad(1, 1, 0.1, [f64::INFINITY, 0.0]),
            GridError::Origin(..)
        ));
        assert!(matches!(bad(0, 1, 0.1, [0.0; 2]), GridError::Empty { .. }));
        assert!(matches!(
            bad(1 << 20, 1 << 20, 0.1, [0.0; 2]),
            GridError::TooLarge { .. }
        ));
        assert!(matches!(
            OccupancyGrid::from_cells(2, 2, 0.1, [0.0; 2], vec![Cell::Free; 3]),
            Err(GridError::CellCount { got: 3, .. })
        ));
    }
}
