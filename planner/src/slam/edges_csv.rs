//! `edges.csv`: every edge of the final pose graph (odometry and accepted closures) with its
//! measurement and information matrix, so that the evaluation can measure each against the
//! truth, normalised by its own uncertainty (issue 17). RTAB-Map keeps the same in its database
//! (`Link` with its information matrix; reference `slam-and-metrics.md` §2.4).

use std::io::{self, Write};

use crate::graph::{EdgeKind, PoseGraph};

/// The header of `edges.csv`. The measurement is node `to` in the frame of node `from`; the
/// information matrix (x, y, θ) is in the graph's residual frame
/// ([`crate::graph::residual::residual`]), its six upper-triangle entries.
pub const EDGES_CSV_HEADER: &str = "kind,from,to,from_stamp_s,to_stamp_s,dx,dy,dtheta,\
info_xx,info_xy,info_xt,info_yy,info_yt,info_tt";

fn stamp(ns: u64) -> String {
    format!("{}.{:09}", ns / 1_000_000_000, ns % 1_000_000_000)
}

/// Writes one row per edge of `graph`, in the graph's order. Floats are Rust's shortest
/// round-trip form, so a reader gets the bits back.
pub fn write_edges_csv(graph: &PoseGraph, out: &mut impl Write) -> io::Result<()> {
    writeln!(out, "{EDGES_CSV_HEADER}")?;
    let nodes = graph.nodes();
    for e in graph.edges() {
        let (Some(a), Some(b)) = (nodes.get(e.from as usize), nodes.get(e.to as usize)) else {
            continue;
        };
        let kind = match e.kind {
            EdgeKind::Odometry => "odometry",
            EdgeKind::LoopClosure => "closure",
        };
        let i = e.information();
        let z = e.measurement;
        writeln!(
            out,
            "{kind},{},{},{},{},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
            e.from,
            e.to,
            stamp(a.stamp),
            stamp(b.stamp),
            z.x,
            z.y,
            z.theta,
            i[(0, 0)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 1)],
            i[(1, 2)],
            i[(2, 2)],
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::{Edge, Pose2};
    use nalgebra::Matrix3;

    #[test]
    fn each_edge_is_a_row_with_its_stamps_measurement_and_information_bits() {
        let mut g = PoseGraph::new();
        let a = g
            .add_node(Pose2::new(0.0, 0.0, 0.0), 1_500_000_000)
            .unwrap();
        let b = g
            .add_node(Pose2::new(0.3, 0.0, 0.1), 2_033_000_001)
            .unwrap();
        let z = Pose2::new(0.1 + 0.2, -1.0 / 3.0, 0.1);
        let cov = Matrix3::new(1e-4, 1e-5, 0.0, 1e-5, 2e-4, 0.0, 0.0, 0.0, 3e-3);
        g.add_edge(Edge::from_covariance(EdgeKind::Odometry, a, b, z, cov).unwrap())
            .unwrap();
        g.add_edge(Edge::from_covariance(EdgeKind::LoopClosure, b, a, z, cov).unwrap())
            .unwrap();
        let mut out = Vec::new();
        write_edges_csv(&g, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0], EDGES_CSV_HEADER);
        let f: Vec<&str> = lines[1].split(',').collect();
        assert_eq!(
            &f[..5],
            ["odometry", "0", "1", "1.500000000", "2.033000001"]
        );
        // Shortest round-trip floats: the bits come back.
        assert_eq!(f[5].parse::<f64>().unwrap(), 0.1 + 0.2);
        assert_eq!(f[6].parse::<f64>().unwrap(), -1.0 / 3.0);
        let info = g.edges()[0].information();
        assert_eq!(f[8].parse::<f64>().unwrap(), info[(0, 0)]);
        assert_eq!(f[13].parse::<f64>().unwrap(), info[(2, 2)]);
        assert!(lines[2].starts_with("closure,1,0,2.033000001,1.500000000,"));
    }
}
