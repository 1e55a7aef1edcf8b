//! `--no-record-topics LIST` of `swivel explore` and `swivel run`: the topics left out of the
//! simulator's (`sim.mcap`) and the planner's (`planner.mcap`) recordings, each name checked and
//! handed to the process that records it.

use planner::recording::{PlannerTopic, PlannerTopics};
use sim_bridge::recording::{SimTopic, SimTopics, split_list};

/// The topics switched off, split by recorder.
#[derive(Debug, Clone)]
pub struct RecordTopics {
    sim: SimTopics,
    planner: PlannerTopics,
    sim_off: Vec<&'static str>,
    planner_off: Vec<&'static str>,
}

impl RecordTopics {
    /// Parses `--no-record-topics`; an unknown name is one line naming the recordable ones.
    pub fn parse(list: Option<&str>) -> Result<Self, String> {
        let mut topics = Self {
            sim: SimTopics::ALL,
            planner: PlannerTopics::ALL,
            sim_off: Vec::new(),
            planner_off: Vec::new(),
        };
        for name in list.map(split_list).into_iter().flatten() {
            if let Some(t) = SimTopic::from_name(name) {
                if topics.sim.records(t) {
                    topics.sim = topics.sim.without(t);
                    topics.sim_off.push(t.name());
                }
            } else if let Some(t) = PlannerTopic::from_name(name) {
                if topics.planner.records(t) {
                    topics.planner = topics.planner.without(t);
                    topics.planner_off.push(t.name());
                }
            } else {
                return Err(format!(
                    "--no-record-topics: unknown topic {name:?} (sim.mcap records {}; planner.mcap \
                     records {}; control.mcap always records rt-core's inputs and outputs)",
                    SimTopic::ALL.map(SimTopic::name).join(", "),
                    PlannerTopic::ALL.map(PlannerTopic::name).join(", ")
                ));
            }
        }
        Ok(topics)
    }

    /// The simulator's (or sensor player's) topics.
    pub fn sim(&self) -> SimTopics {
        self.sim
    }

    /// The planner's topics.
    pub fn planner(&self) -> PlannerTopics {
        self.planner
    }

    /// `--no-record-topics LIST` for sim-bridge or the sensor player, if any of theirs is off.
    pub fn sim_args(&self) -> Vec<String> {
        Self::args(&self.sim_off)
    }

    /// `--no-record-topics LIST` for the planner, if any of its topics is off.
    pub fn planner_args(&self) -> Vec<String> {
        Self::args(&self.planner_off)
    }

    fn args(off: &[&str]) -> Vec<String> {
        if off.is_empty() {
            Vec::new()
        } else {
            vec!["--no-record-topics".to_owned(), off.join(",")]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_go_to_the_process_that_records_them() {
        let t = RecordTopics::parse(Some("scan, plan,camera,scan")).unwrap();
        assert_eq!(t.sim_args(), ["--no-record-topics", "scan,camera"]);
        assert_eq!(t.planner_args(), ["--no-record-topics", "plan"]);
        assert!(!t.sim().records(SimTopic::Scan));
        assert!(t.sim().records(SimTopic::GroundTruth));
        assert!(!t.planner().records(PlannerTopic::Plan));
        let none = RecordTopics::parse(None).unwrap();
        assert!(none.sim_args().is_empty() && none.planner_args().is_empty());
        assert_eq!(none.sim(), SimTopics::ALL);
    }

    #[test]
    fn an_unknown_name_is_refused_with_the_recordable_ones() {
        let err = RecordTopics::parse(Some("scan,state")).unwrap_err();
        assert!(err.contains("unknown topic \"state\""), "{err}");
        assert!(
            err.contains("imu/base") && err.contains("odom/icp"),
            "{err}"
        );
    }
}
