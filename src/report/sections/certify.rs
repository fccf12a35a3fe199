//! The certification section: the verdict, the counts, the stable window
//! and the per-speed figure of every certification.

use crate::report::content::CertifyResults;
use crate::report::format::{rpm, sig};
use crate::report::render::{Block, Section, TableRow};
use crate::report::ResultSet;

/// Certifications: the verdict, the counts, the stable window, the first
/// failure, and the per-speed figure.
pub(in crate::report) fn certify(sets: &[ResultSet]) -> Option<Section> {
    let mut blocks = vec![];
    for set in sets {
        let Some(CertifyResults(r)) = set.get::<CertifyResults>() else {
            continue;
        };
        let s = &r.score;
        let row = |name: &str, value: String| (vec![name.to_string(), value], vec![]);
        let window = s
            .window
            .map(|(a, b)| format!("{}–{} rpm ({} rpm wide)", rpm(a), rpm(b), rpm(b - a)))
            .unwrap_or_else(|| "none (the required window is not stable)".into());
        let stable = r.speeds.iter().filter(|v| v.stable).count();
        let rows: Vec<TableRow> = vec![
            row(
                "design",
                crate::results::robust::design_text(&r.settings.space.vars, &s.design),
            ),
            row("verdict", r.status.to_string()),
            row(
                "cases x starts x speeds",
                format!(
                    "{} x {} x {} ({} point analyses; factor {})",
                    s.scenarios, s.starts, s.speeds, s.analyses, r.factor
                ),
            ),
            row("stable window", window),
            row(
                "stable grid speeds",
                format!("{stable} of {}", r.speeds.len()),
            ),
            row(
                "worst dynamic factor (window, or required window)",
                sig(s.worst_dynamic_factor, 3),
            ),
            row(
                "failing checks in the required window",
                format!("{:.1} %", 100.0 * s.violation),
            ),
        ];
        blocks.push(Block::Para(format!("{}: {}", r.study, r.answer)));
        blocks.push(Block::Table {
            header: vec!["quantity".into(), "value".into()],
            rows,
            row_class: "design".into(),
        });
        let svg = set.dir.join("certify.svg");
        if svg.is_file() {
            blocks.push(Block::Figure {
                svg,
                caption: "Certification: the largest share of bad starts over the cases, and the worst dynamic factor, at each speed.".into(),
            });
        }
    }
    (!blocks.is_empty()).then(|| Section {
        id: "certify".into(),
        title: "Certification".into(),
        blocks,
    })
}
