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
            let sets: String = p
                .overrides
                .iter()
                .map(|o| format!(" --set {}", shell_word(o)))
                .collect();
            let to = if s.rel == "." {
                "this folder".to_string()
            } else {
                format!("{} of this folder", s.rel)
            };
            format!(
                "gearchaos run {}{sets}   # results as in {to}",
                shell_word(&p.study_file)
            )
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

/// `s` as one POSIX shell word: as it is when it holds only safe
/// characters, else single-quoted (a `'` inside written as `'\''`), so the
/// command can be pasted.
fn shell_word(s: &str) -> String {
    let safe = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_./=:+-,@%".contains(c));
    if safe {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}
