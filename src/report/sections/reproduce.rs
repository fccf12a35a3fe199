//! The reproduction section: the solver and classification settings and
//! the commands that reproduce the results.

use crate::report::render::{Block, Section, TableRow};
use crate::report::ResultSet;

/// Settings and commands that reproduce the results.
pub(in crate::report) fn reproduce(sets: &[ResultSet]) -> Section {
    let p = sets[0].parameters();
    let mut rows = vec![];
    let as_rows = |prefix: &str, v: serde_json::Value, rows: &mut Vec<TableRow>| {
        for (k, v) in v.as_object().into_iter().flatten() {
            rows.push((vec![format!("{prefix}.{k}"), v.to_string()], vec![]));
        }
    };
    as_rows(
        "solver",
        serde_json::to_value(&p.solver).unwrap_or_default(),
        &mut rows,
    );
    as_rows(
        "classify",
        serde_json::to_value(p.classify).unwrap_or_default(),
        &mut rows,
    );
    let mut cmds: Vec<String> = sets
        .iter()
        .map(|s| {
            let p = s.parameters();
            let sets: String = p.overrides.iter().map(|o| format!(" --set {o}")).collect();
            format!("gearchaos run {}{sets}   # -> {}", p.study_file, s.rel)
        })
        .collect();
    cmds.dedup();
    Section {
        id: "reproduce".into(),
        title: "Reproducing these results".into(),
        blocks: vec![
            Block::Para(format!(
                "gearchaos {} — results are deterministic (same input, same output, any thread count). Integration: RK4 with steps ending on every backlash switch; the grid and the transient of each point follow from the settings below (transient long enough in tau for the slowest mode to decay by settle_factor).",
                p.gearchaos_version
            )),
            Block::Table {
                header: vec!["setting".into(), "value".into()],
                rows,
                row_class: "setting".into(),
            },
            Block::Bullets(cmds),
        ],
    }
}
