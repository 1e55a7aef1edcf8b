//! Line of sight on the log-odds map: occupied cells block, unknown and free cells let the view
//! through (reference §3.2 step 4: only nearer *occupied* cells occlude; §3.4: octomap `castRay`
//! ignoring unknown space).

use std::ops::ControlFlow;

use model::grid::{Cell, CellIndex};
use model::raycast::Ray;

use crate::mapping::LogOddsGrid;

/// An occluder must be entered this much before the target point, m, so that a target lying on
/// the face of a wall cell is not hidden by that same wall (far below a cell, above the snap).
const FACE_SNAP: f64 = 1e-9;

/// Whether `to` is visible from `from`: no occupied cell other than `target` (the cell being
/// looked at, which is seen even when occupied) and the viewer's own cell (the camera is inside
/// it) is touched strictly before `to`. A ray that passes exactly through the corner between two
/// occupied cells is blocked, as the ray caster seals such corners (`model::raycast`).
pub(crate) fn line_of_sight(
    map: &LogOddsGrid,
    from: [f64; 2],
    to: [f64; 2],
    target: Option<CellIndex>,
) -> bool {
    let dist = (to[0] - from[0]).hypot(to[1] - from[1]);
    let Some(ray) = Ray::new(from, [to[0] - from[0], to[1] - from[1]]) else {
        return true;
    };
    let own = map.geometry().cell_of(from);
    let mut clear = true;
    map.geometry().visit_cells(&ray, dist, |visit| {
        if visit.enter >= dist - FACE_SNAP {
            return ControlFlow::Break(());
        }
        if Some(visit.cell) == target || Some(visit.cell) == own {
            return ControlFlow::Continue(());
        }
        if map.state(visit.cell) == Some(Cell::Occupied) {
            clear = false;
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    clear
}
