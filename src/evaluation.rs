//! A finished exploring run's evaluation outputs, the same for `swivel explore` (truth in memory)
//! and `swivel run` (truth read back from sim-bridge's recordings): `ground_truth.tum`,
//! `truth.csv`, then through `eval` `metrics.json`, `series.csv`, `map.png` and the plots.

use std::io::Write;
use std::path::Path;

use eval::truth::{DEFAULT_ROW_INTERVAL_S, TruthRow, TruthSample, TruthTrack, write_truth_csv};
use model::grid::OccupancyGrid;
use publishers::Message;
use publishers::msg::ground_truth::GroundTruth;
use publishers::recorder::{Recording, incarnation_file};
use sim_bridge::ground_truth::{TumFrame, write_tum};

/// `truth.csv`'s rows from every ground-truth sample.
pub fn truth_rows(truth: &[GroundTruth]) -> Vec<TruthRow> {
    let mut track = TruthTrack::new(DEFAULT_ROW_INTERVAL_S);
    for g in truth {
        track.push(&TruthSample {
            time_s: g.header.stamp_ns as f64 * 1e-9,
            pose: g.pose,
            camera_angle: g.camera_angle,
            wheel_rotation: g.wheel_rotation,
            joint_rotation: g.joint_rotation,
            collisions: g.collisions,
        });
    }
    track.finish()
}

/// Writes `ground_truth.tum` (camera frame, every sample) and `truth.csv` into `dir`.
pub fn write_truth_files(dir: &Path, truth: &[GroundTruth]) -> Result<(), String> {
    let write = |name: &str, body: &dyn Fn(&mut dyn Write) -> std::io::Result<()>| {
        let path = dir.join(name);
        let run = || -> std::io::Result<()> {
            let mut w = std::io::BufWriter::new(model::regular_file::create_regular(&path)?);
            body(&mut w)?;
            w.flush()
        };
        run().map_err(|e| format!("{}: {e}", path.display()))
    };
    write("ground_truth.tum", &|w| {
        write_tum(&mut &mut *w, truth, TumFrame::Camera)
    })?;
    let rows = truth_rows(truth);
    write("truth.csv", &|w| write_truth_csv(&rows, &mut &mut *w))
}

/// The ground truth sim-bridge recorded in `dir` (`sim.mcap`, then each restarted incarnation's
/// `sim.K.mcap`), in time order; a later incarnation's samples replace nothing, they continue
/// from where the earlier one was resumed.
pub fn recorded_truth(dir: &Path) -> Result<Vec<GroundTruth>, String> {
    let mut out: Vec<GroundTruth> = Vec::new();
    for k in 0.. {
        let path = incarnation_file(dir, "sim", k);
        if !path.is_file() {
            if k == 0 {
                return Err(format!("{}: no simulator recording", path.display()));
            }
            break;
        }
        let recording = Recording::open(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        for m in &recording.messages {
            if m.topic == publishers::topic::GROUND_TRUTH.name {
                // As a subscriber takes it: this type by name and size, and valid.
                let g = (m.type_name == GroundTruth::TYPE_NAME)
                    .then(|| bytemuck::try_pod_read_unaligned::<GroundTruth>(&m.payload).ok())
                    .flatten()
                    .ok_or_else(|| {
                        format!(
                            "{}: a ground-truth message at {} ns is no {}",
                            path.display(),
                            m.stamp_ns,
                            GroundTruth::TYPE_NAME
                        )
                    })?;
                g.validate().map_err(|e| {
                    format!(
                        "{}: the ground truth at {} ns is invalid: {e}",
                        path.display(),
                        m.stamp_ns
                    )
                })?;
                // A restarted sim resumes at or after the last instant the earlier one recorded.
                if out
                    .last()
                    .is_none_or(|l| g.header.stamp_ns > l.header.stamp_ns)
                {
                    out.push(g);
                }
            }
        }
    }
    Ok(out)
}

/// Evaluates the exploring run in `dir` (its truth files already written) against the world's
/// ground-truth grid, writes `metrics.json`, `series.csv` and the pictures, and returns the
/// metrics.
pub fn evaluate(
    dir: &Path,
    truth_grid: &OccupancyGrid,
    duration_s: f64,
) -> Result<eval::RunMetrics, String> {
    let evaluation = eval::evaluate_run(dir, truth_grid, duration_s).map_err(|e| e.to_string())?;
    eval::write_evaluation(dir, &evaluation).map_err(|e| e.to_string())?;
    write_pictures(dir, &evaluation)?;
    Ok(evaluation.metrics)
}

/// Pixels per map cell in `map.png` (0.05 m cells: 40 px per metre).
const MAP_PNG_SCALE: u32 = 2;

/// Unknown border kept around the known cells and the trajectories in `map.png`, cells (1 m).
const MAP_PNG_MARGIN_CELLS: usize = 20;

/// The part of `grid` holding its known cells and `points`, with `margin` cells around them: the
/// planner's map is a fixed 32 m square, mostly unknown, and the picture is about the known part.
fn crop<'a>(
    grid: &OccupancyGrid,
    points: impl Iterator<Item = &'a [f64; 2]>,
    margin: usize,
) -> OccupancyGrid {
    use model::grid::{Cell, CellIndex};
    let (w, h) = (grid.width(), grid.height());
    let mut lo = [usize::MAX; 2];
    let mut hi = [0usize; 2];
    let mut see = |x: usize, y: usize| {
        lo = [lo[0].min(x), lo[1].min(y)];
        hi = [hi[0].max(x), hi[1].max(y)];
    };
    for (i, c) in grid.cells().iter().enumerate() {
        if *c != Cell::Unknown {
            see(i % w, i / w);
        }
    }
    for p in points {
        if let Some(c) = grid.cell_of(*p) {
            see(c.x, c.y);
        }
    }
    if lo[0] > hi[0] {
        return grid.clone();
    }
    let (x0, y0) = (lo[0].saturating_sub(margin), lo[1].saturating_sub(margin));
    let (x1, y1) = ((hi[0] + margin).min(w - 1), (hi[1] + margin).min(h - 1));
    let mut cells = Vec::with_capacity((x1 - x0 + 1) * (y1 - y0 + 1));
    for y in y0..=y1 {
        for x in x0..=x1 {
            cells.push(grid.get(CellIndex::new(x, y)).unwrap_or(Cell::Unknown));
        }
    }
    let r = grid.resolution();
    let [ox, oy] = grid.origin();
    OccupancyGrid::from_cells(
        x1 - x0 + 1,
        y1 - y0 + 1,
        r,
        [ox + x0 as f64 * r, oy + y0 as f64 * r],
        cells,
    )
    .unwrap_or_else(|_| grid.clone())
}

/// `map.png` (the final map with the true and the SLAM trajectories and the accepted loop
/// closures) and the three curves of the run as SVG.
fn write_pictures(dir: &Path, evaluation: &eval::RunEvaluation) -> Result<(), String> {
    use eval::plot::{Band, BandPoint, LineChart, MapLayers, write_line_chart_svg, write_map_png};

    let named =
        |name: &str, e: &dyn std::fmt::Display| format!("{}: {e}", dir.join(name).display());
    let map = model::map_io::load(&dir.join("map.yaml")).map_err(|e| named("map.yaml", &e))?;
    let slam: Vec<[f64; 2]> = eval::read_tum(&dir.join("slam.tum"))
        .map_err(|e| named("slam.tum", &e))?
        .iter()
        .map(|p| [p.p[0], p.p[1]])
        .collect();
    let loops = std::fs::File::open(dir.join("loops.csv"))
        .map_err(|e| named("loops.csv", &e))
        .and_then(|f| {
            eval::run_files::read_loops_csv(std::io::BufReader::new(f))
                .map_err(|e| named("loops.csv", &e))
        })?;
    let closures: Vec<([f64; 2], [f64; 2])> = loops
        .iter()
        .filter(|l| l.accepted)
        .filter_map(|l| Some((*slam.get(l.from)?, *slam.get(l.to)?)))
        .collect();
    let truth: Vec<[f64; 2]> = evaluation.truth.iter().map(|r| [r.x, r.y]).collect();
    let grid = crop(&map.grid, truth.iter().chain(&slam), MAP_PNG_MARGIN_CELLS);
    let layers = MapLayers {
        grid: &grid,
        truth: &truth,
        estimate: &slam,
        closures: &closures,
    };
    write_map_png(&dir.join("map.png"), &layers, MAP_PNG_SCALE)
        .map_err(|e| named("map.png", &e))?;

    let curve = |name: &str,
                 x: &dyn Fn(&eval::bucket::Bucket) -> f64,
                 y: &dyn Fn(&eval::bucket::Bucket) -> f64| Band {
        name: name.to_owned(),
        points: evaluation
            .series
            .iter()
            .map(|b| BandPoint {
                x: x(b),
                mean: y(b),
                std: None,
            })
            .collect(),
    };
    let charts = [
        (
            "entropy_vs_time.svg",
            "Normalised map entropy over time",
            "time (s)",
            "normalised entropy (bits per known cell)",
            curve("entropy", &|b| b.time_s, &|b| b.normalized_entropy),
        ),
        (
            "entropy_vs_path.svg",
            "Normalised map entropy over the path travelled",
            "path length (m)",
            "normalised entropy (bits per known cell)",
            curve("entropy", &|b| b.path_length_m, &|b| b.normalized_entropy),
        ),
        (
            "explored_vs_time.svg",
            "Explored (known) area over time",
            "time (s)",
            "known area (m²)",
            curve("known area", &|b| b.time_s, &|b| b.known_area_m2),
        ),
    ];
    for (file, title, x_label, y_label, band) in charts {
        let series = [band];
        let chart = LineChart {
            title,
            x_label,
            y_label,
            series: &series,
            y_range: None,
        };
        write_line_chart_svg(&dir.join(file), &chart).map_err(|e| named(file, &e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;
    use publishers::recorder::RecordingWriter;

    /// A run directory whose `sim.mcap` holds one ground-truth message of `type_name` at x.
    fn run_with_truth(label: &str, type_name: &str, x: f64) -> std::path::PathBuf {
        let dir =
            std::env::temp_dir().join(format!("swivel-evaluation-{label}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let mut g = GroundTruth::zeroed();
        g.pose = [x, 0.0, 0.0];
        let mut w = RecordingWriter::create(dir.join("sim.mcap")).unwrap();
        let id = w
            .add_topic(
                publishers::topic::GROUND_TRUTH.name,
                type_name,
                std::mem::size_of::<GroundTruth>(),
            )
            .unwrap();
        w.write(id, 1, 0, g.as_bytes()).unwrap();
        w.finish().unwrap();
        dir
    }

    #[test]
    fn recorded_truth_is_taken_as_a_subscriber_takes_it() {
        let good = run_with_truth("good", GroundTruth::TYPE_NAME, 2.0);
        assert_eq!(recorded_truth(&good).unwrap()[0].pose[0], 2.0);
        let nan = run_with_truth("nan", GroundTruth::TYPE_NAME, f64::NAN);
        let e = recorded_truth(&nan).unwrap_err();
        assert!(e.contains("is invalid"), "{e}");
        let foreign = run_with_truth("foreign", "swivel.Other", 2.0);
        let e = recorded_truth(&foreign).unwrap_err();
        assert!(e.contains("is no swivel.GroundTruth"), "{e}");
        for d in [good, nan, foreign] {
            std::fs::remove_dir_all(d).ok();
        }
    }
}
