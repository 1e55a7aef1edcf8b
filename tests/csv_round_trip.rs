//! Every kind of CSV file the project writes, written by its own writer and read back with the
//! project's reader (`eval::csv_table`): the same fields come back, a text holding a comma or a
//! quote included, and the numeric files keep the bytes they had before the `csv` crate wrote
//! them.

use eval::bucket::{Bucket, read_series_csv, write_series_csv};
use eval::csv_table::Table;
use eval::report::directions::directions_csv;
use eval::report::paper::comparison_csv;
use eval::report::tables::table_csv;
use eval::report::{
    CLAIMS, ComparisonRow, DirectionRow, Metric, ScenarioRow, Stat, Verdict, WorldTable,
};
use eval::run_files::{read_loops_csv, read_map_samples_csv};
use eval::truth::{TruthRow, read_truth_csv, write_truth_csv};
use planner::active::MapSample;
use planner::active::node::PlanLogEntry;
use planner::active::outputs::{write_map_samples, write_plans};
use planner::explore::io::PlanReason;
use planner::slam::{ClosureKind, ClosureReason, ClosureRecord, write_loops_csv};
use publishers::Header;
use publishers::msg::control::MotorCommand;
use sim_bridge::command_latency::{CommandLatencyLog, parse_csv};

/// A world name with a comma and a quote, the case a hand-rolled `split(',')` got wrong.
const AWKWARD: &str = "small, \"odd\" house";

fn written(write: impl FnOnce(&mut Vec<u8>) -> std::io::Result<()>) -> String {
    let mut out = Vec::new();
    write(&mut out).unwrap();
    String::from_utf8(out).unwrap()
}

/// Field `name` of every row of `text`, read by the project's reader.
fn column(text: &str, name: &str) -> Vec<String> {
    let t = Table::read(text.as_bytes()).unwrap();
    let k = t.column(name).unwrap();
    t.rows
        .iter()
        .map(|r| r.text(k).unwrap().to_owned())
        .collect()
}

#[test]
fn truth_csv_reads_back_with_unchanged_bytes() {
    let row = TruthRow {
        time_s: 1.25,
        x: -0.5,
        y: 2.0,
        yaw: 1.234_567_89,
        camera_angle: -1e-7,
        path_length_m: 10.0,
        robot_rotation_rad: 0.1,
        camera_heading_rotation_rad: 0.2,
        joint_rotation_rad: 0.3,
        wheel_rotation_rad: [1.0, 2.0, 3.0],
        collisions: 4,
    };
    let text = written(|w| write_truth_csv(&[row], w));
    assert_eq!(
        text,
        "time_s,x,y,yaw,camera_angle,path_length_m,robot_rotation_rad,camera_heading_rotation_rad,\
         joint_rotation_rad,wheel0_rotation_rad,wheel1_rotation_rad,wheel2_rotation_rad,collisions\n\
         1.250,-0.500000,2.000000,1.234568,-0.000000,10.000000,0.100000,0.200000,0.300000,\
         1.000000,2.000000,3.000000,4\n"
    );
    let back = read_truth_csv(text.as_bytes()).unwrap();
    assert_eq!(back.len(), 1);
    assert_eq!((back[0].x, back[0].collisions), (-0.5, 4));
}

#[test]
fn series_csv_reads_back_with_unchanged_bytes() {
    let b = Bucket {
        bin: 0,
        time_s: 2.0,
        path_length_m: 0.5,
        known_area_m2: 12.25,
        entropy_bits: 100.0,
        normalized_entropy: 0.123_456_789_1,
        padded: true,
    };
    let text = written(|w| write_series_csv(&[b], w));
    assert_eq!(
        text,
        "bin,time_s,path_length_m,known_area_m2,entropy_bits,normalized_entropy,padded\n\
         0,2.000,0.500000,12.250000,100.000000,0.123456789,1\n"
    );
    assert_eq!(read_series_csv(text.as_bytes()).unwrap()[0].bin, 0);
}

#[test]
fn planner_csvs_read_back_with_unchanged_bytes() {
    let mut rejected = ClosureRecord::attempt(12_000_000_001, ClosureKind::Visual, 9, 2, 0.5, 0);
    rejected.reason = ClosureReason::TooFewFeatures;
    let mut accepted = ClosureRecord::attempt(3_500_000_000, ClosureKind::Proximity, 4, 1, 0.9, 77);
    accepted.accepted = true;
    accepted.error_sigma = 1.5;
    let loops = written(|w| write_loops_csv(&[rejected, accepted], w));
    assert_eq!(
        loops,
        "stamp_s,kind,from,to,accepted,reason,score,inliers,error_sigma\n\
         12.000000001,visual,9,2,false,too_few_features,0.500000,0,NaN\n\
         3.500000000,proximity,4,1,true,accepted,0.900000,77,1.500000\n"
    );
    let back = read_loops_csv(loops.as_bytes()).unwrap();
    assert_eq!(
        (back[1].kind.as_str(), back[1].accepted),
        ("proximity", true)
    );
    assert_eq!(column(&loops, "reason")[0], "too_few_features");

    let plan = PlanLogEntry {
        stamp_ns: 1_234_000_000,
        plan_id: 7,
        reason: PlanReason::NewGoal,
        goal: [1.0, -2.0],
        robot: [0.5, 0.25, -0.125],
        waypoints: 12,
    };
    let plans = written(|w| write_plans(&[plan], w));
    assert_eq!(
        plans,
        format!(
            "stamp_s,plan_id,reason,goal_x,goal_y,robot_x,robot_y,robot_yaw,waypoints\n\
             1.234,7,{},1.000,-2.000,0.500,0.250,-0.1250,12\n",
            PlanReason::NewGoal.as_str()
        )
    );
    assert_eq!(column(&plans, "plan_id"), ["7"]);

    let sample = MapSample {
        stamp_ns: 2_000_000_000,
        known_area_m2: 12.5,
        entropy_bits: 1000.0,
        normalized_entropy: 0.25,
        keyframes: 7,
        closures: 1,
    };
    let samples = written(|w| write_map_samples(&[sample], w));
    assert_eq!(
        samples,
        "time_s,known_area_m2,entropy_bits,normalized_entropy,keyframes,closures\n\
         2.000,12.5000,1000.000,0.250000,7,1\n"
    );
    assert_eq!(
        read_map_samples_csv(samples.as_bytes()).unwrap()[0].known_area_m2,
        12.5
    );
}

#[test]
fn command_latency_csv_reads_back_with_unchanged_bytes() {
    let mut log = CommandLatencyLog::with_capacity(2);
    let command = |stamp_ns, seq| MotorCommand {
        header: Header { stamp_ns, seq },
        wheel_rates: [0.0; 3],
        joint_rate: 0.0,
        source_stamp_ns: stamp_ns - 10,
    };
    log.push(150, &command(120, 1));
    log.push(u64::MAX, &command(220, 2));
    let text = written(|w| log.write_csv(w));
    assert_eq!(
        text,
        "received_ns,command_stamp_ns,source_stamp_ns,seq\n150,120,110,1\n18446744073709551615,220,210,2\n"
    );
    assert_eq!(parse_csv(&text).unwrap(), log.rows());
    assert_eq!(column(&text, "received_ns")[1], u64::MAX.to_string());
    // An empty log still has its header.
    let empty = written(|w| CommandLatencyLog::with_capacity(0).write_csv(w));
    assert_eq!(empty, "received_ns,command_stamp_ns,source_stamp_ns,seq\n");
    assert!(parse_csv(&empty).unwrap().is_empty());
}

#[test]
fn report_csvs_quote_a_comma_and_read_back() {
    let stat = Some(Stat {
        mean: 0.75,
        std: 0.05,
        n: 3,
    });
    let table = WorldTable {
        world: AWKWARD.to_owned(),
        rows: vec![ScenarioRow {
            scenario: "hh, merged".to_owned(),
            n: 3,
            stats: [stat; Metric::ALL.len()],
        }],
    };
    let text = table_csv(&table);
    assert!(
        text.contains("\n\"hh, merged\",3,0.750000,0.050000,"),
        "{text}"
    );
    assert_eq!(column(&text, "scenario"), ["hh, merged"]);
    assert_eq!(column(&text, "bac_mean"), ["0.750000"]);

    let comparison = comparison_csv(&[ComparisonRow {
        world: AWKWARD.to_owned(),
        scenario: "hh".to_owned(),
        metric: Metric::Bac,
        ours: stat,
        paper: Stat {
            mean: 0.825,
            std: 0.01,
            n: 20,
        },
        relative_difference: None,
    }]);
    assert_eq!(
        comparison,
        "world,scenario,metric,n,ours_mean,ours_std,paper_mean,paper_std,relative_difference\n\
         \"small, \"\"odd\"\" house\",hh,bac,3,0.750000,0.050000,0.825000,0.010000,\n"
    );
    assert_eq!(column(&comparison, "world"), [AWKWARD]);
    assert_eq!(column(&comparison, "relative_difference"), [""]);

    // directions.csv: every shipped claim, one of which states "(Y0, Y0_NC)".
    let rows: Vec<DirectionRow> = CLAIMS
        .iter()
        .map(|claim| DirectionRow {
            world: "cafe".to_owned(),
            claim: *claim,
            baseline: "a".to_owned(),
            paper_baseline: None,
            ours: Some(-0.2),
            ours_verdict: Verdict::Reproduced,
            paper: None,
            paper_verdict: Verdict::Undetermined,
        })
        .collect();
    let directions = directions_csv(&rows);
    let stated = column(&directions, "stated");
    assert_eq!(stated.len(), CLAIMS.len());
    for (read, claim) in stated.iter().zip(CLAIMS) {
        assert_eq!(read, claim.stated);
    }
    assert!(stated.iter().any(|s| s.contains("(Y0, Y0_NC)")));
    assert_eq!(column(&directions, "ours")[0], "-0.200000");
    assert_eq!(column(&directions, "paper_reproduced")[0], "n/a");
}
