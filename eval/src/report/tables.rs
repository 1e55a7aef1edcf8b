//! The per-world results tables: one row per scenario with the mean and population std over its
//! complete trials of the paper's four columns (Tables II and III: BAC, wheel rotation per metre,
//! ATE RMSE, loops per metre) and of the further metrics, and their CSV form `table_<world>.csv`.

use super::collect::Collected;
use super::csv;
use super::metric::Metric;
use super::stats::Stat;

/// One scenario's row.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioRow {
    pub scenario: String,
    /// Complete trials.
    pub n: usize,
    /// One statistic per [`Metric::ALL`], in that order; `None` where no trial has the value.
    pub stats: [Option<Stat>; Metric::ALL.len()],
}

impl ScenarioRow {
    pub fn stat(&self, metric: Metric) -> Option<Stat> {
        Metric::ALL
            .iter()
            .position(|m| *m == metric)
            .and_then(|i| self.stats[i])
    }
}

/// One world's table.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldTable {
    pub world: String,
    /// In the paper's scenario order.
    pub rows: Vec<ScenarioRow>,
}

impl WorldTable {
    pub fn row(&self, scenario: &str) -> Option<&ScenarioRow> {
        self.rows.iter().find(|r| r.scenario == scenario)
    }
}

/// The tables of every world with complete trials, in world order.
pub fn world_tables(collected: &Collected) -> Vec<WorldTable> {
    collected
        .worlds()
        .into_iter()
        .map(|world| WorldTable {
            world: world.to_owned(),
            rows: collected
                .scenarios(world)
                .into_iter()
                .map(|scenario| {
                    let trials: Vec<_> = collected.of(world, scenario).collect();
                    ScenarioRow {
                        scenario: scenario.to_owned(),
                        n: trials.len(),
                        stats: Metric::ALL
                            .map(|m| Stat::of(trials.iter().map(|t| m.value(&t.metrics)))),
                    }
                })
                .collect(),
        })
        .collect()
}

/// The header fields of `table_<world>.csv`: `scenario,n`, then `<key>_mean,<key>_std` for every
/// [`Metric::ALL`], then `<key>_n` (trials that have the value) for the optional ones.
pub fn table_csv_header() -> Vec<String> {
    let mut fields = vec!["scenario".to_owned(), "n".to_owned()];
    for m in Metric::ALL {
        fields.push(format!("{}_mean", m.key()));
        fields.push(format!("{}_std", m.key()));
    }
    for m in Metric::ALL.into_iter().filter(|m| m.optional()) {
        fields.push(format!("{}_n", m.key()));
    }
    fields
}

/// `table_<world>.csv`: [`table_csv_header`] and a line per scenario; a statistic no trial has
/// is empty.
pub fn table_csv(table: &WorldTable) -> String {
    let mut out = csv::Document::new(table_csv_header());
    for row in &table.rows {
        let mut fields = vec![row.scenario.clone(), row.n.to_string()];
        for m in Metric::ALL {
            let s = row.stat(m);
            fields.push(csv::number(s.map(|s| s.mean)));
            fields.push(csv::number(s.map(|s| s.std)));
        }
        for m in Metric::ALL.into_iter().filter(|m| m.optional()) {
            fields.push(row.stat(m).map_or(0, |s| s.n).to_string());
        }
        out.record(fields);
    }
    out.finish()
}
