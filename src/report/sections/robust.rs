//! The robust design section: the recommended band, its scores, its
//! re-verification and margins, the nominal design and the Pareto set.

use crate::report::content::RobustResults;
use crate::report::format::{rpm, sig};
use crate::report::render::{Block, Section, TableRow};
use crate::report::ResultSet;

/// The robust design studies: the recommended band, its scores, its
/// re-verification and margins, the nominal design, the Pareto set.
pub(in crate::report) fn robust(sets: &[ResultSet]) -> Option<Section> {
    use crate::results::robust::design_text;
    let studies: Vec<(&ResultSet, &crate::results::robust::RobustReport)> = sets
        .iter()
        .filter_map(|s| s.get::<RobustResults>().map(|r| (s, &r.0)))
        .collect();
    if studies.is_empty() {
        return None;
    }
    let decision =
        crate::report::decision::Decision::of(sets, crate::report::findings::load_limit(sets));
    let mut blocks = vec![];
    for (set, r) in studies {
        let Some(rs) = r.settings.robust.as_ref() else {
            continue;
        };
        let vars = &r.settings.space.vars;
        let window = |s: &crate::optimise::robust::RobustScore| {
            s.window
                .map(|(a, b)| format!("{}–{} rpm ({} rpm wide)", rpm(a), rpm(b), rpm(b - a)))
                .unwrap_or_else(|| "none (the required window is not stable)".into())
        };
        let row = |name: &str, value: String| (vec![name.to_string(), value], vec![]);
        let b = &r.best;
        let v = &r.verification;
        // The label is the decision record's (the one source of what is
        // recommended); a study the record does not answer for keeps the
        // re-verification's word, never "recommended" below the record.
        let answer = decision
            .as_ref()
            .filter(|d| d.certified_by == r.study)
            .and_then(|d| d.band.as_ref());
        let label = match (answer.map(|a| a.recommended), r.ties) {
            (Some(true), 0) => "recommended band".to_string(),
            (Some(true), t) => format!("recommended band (one of {} that tie)", t + 1),
            (_, 0) if r.status == crate::optimise::Status::Verified && answer.is_none() => {
                "best band found (re-verified)".to_string()
            }
            (_, 0) => "best band found (not a recommendation)".to_string(),
            (_, t) => format!(
                "first of {} tied bands (a tie, no winner; not a recommendation)",
                t + 1
            ),
        };
        let mut rows: Vec<TableRow> = vec![
            row(&label, design_text(vars, &b.design)),
            row(
                "required window",
                format!("{}–{} rpm", rpm(rs.required_rpm.0), rpm(rs.required_rpm.1)),
            ),
            row("stable window (search)", window(b)),
            row(
                "margin to the nearest instability",
                format!("{} rpm", rpm(b.margin_rpm)),
            ),
            row(
                "worst-case dynamic factor over the window",
                sig(b.worst_dynamic_factor, 3),
            ),
            row(
                "cases x starts x speeds",
                format!(
                    "{} x {} x {} ({} point analyses)",
                    b.scenarios, b.starts, b.speeds, b.analyses
                ),
            ),
            row(
                "re-verification (2 x speeds, samples, starts)",
                format!(
                    "{}: {} x {} x {}, stable window {}",
                    r.status,
                    v.scenarios,
                    v.starts,
                    v.speeds,
                    window(v)
                ),
            ),
            row(
                "nominal design (the study's own values)",
                format!(
                    "{}: stable window {}",
                    design_text(vars, &r.nominal.design),
                    window(&r.nominal)
                ),
            ),
            row(
                "search",
                format!(
                    "{} distinct designs ({} from cache), {} point analyses; {}",
                    r.evaluations,
                    r.cache_hits,
                    r.analyses,
                    r.stopping.text()
                ),
            ),
        ];
        for m in &r.margins {
            let side = |d: Option<f64>| {
                d.map(|x| sig(x, 3))
                    .unwrap_or_else(|| format!("> {}", sig(m.searched, 3)))
            };
            rows.push(row(
                &format!("band margin of {}", m.key),
                format!("down {}, up {}", side(m.below), side(m.above)),
            ));
        }
        for e in &r.edges {
            rows.push(row(
                &format!("{} end of the window, located", side_name(e.side)),
                format!(
                    "holds at {} rpm, fails at {} rpm (bisected to {} rpm in {} steps, {} point analyses; {:.1} % of the checks fail there)",
                    sig(e.stable_rpm, 6),
                    sig(e.failing_rpm, 6),
                    sig(e.tolerance_rpm, 3),
                    e.steps,
                    e.analyses,
                    100.0 * e.failing_share
                ),
            ));
        }
        blocks.push(Block::Para(format!(
            "{}: the decision record's statements are in the findings; the evidence behind them here.",
            r.study
        )));
        let lrows: Vec<TableRow> = r
            .levers
            .iter()
            .map(|l| {
                let at =
                    crate::report::decision::lever_value_text(&l.values, &l.failure_rpm, |v| {
                        sig(v, 3)
                    });
                (vec![l.key.clone(), l.role.clone(), at], vec![])
            })
            .collect();
        if !lrows.is_empty() {
            blocks.push(Block::Table {
                header: vec![
                    "lever".into(),
                    "role".into(),
                    "failure speed of the failing case at each value".into(),
                ],
                rows: lrows,
                row_class: "design".into(),
            });
        }
        blocks.push(Block::Table {
            header: vec!["quantity".into(), "value".into()],
            rows,
            row_class: "design".into(),
        });
        let prow: Vec<TableRow> = r
            .pareto
            .iter()
            .map(|p| {
                (
                    vec![
                        design_text(vars, &p.design),
                        window(p),
                        sig(p.worst_dynamic_factor, 3),
                    ],
                    vec![],
                )
            })
            .collect();
        if !prow.is_empty() {
            blocks.push(Block::Table {
                header: vec![
                    "Pareto design".into(),
                    "stable window".into(),
                    "worst-case dynamic factor".into(),
                ],
                rows: prow,
                row_class: "design".into(),
            });
        }
        let fig = set.dir.join("pareto.svg");
        if r.pareto.is_empty() {
            // No feasible design: a sentence, not an empty figure.
            blocks.push(Block::Para(format!(
                "No evaluated band is feasible (keeps the required window in every case and start): the Pareto set of {} is empty, so no trade-off figure is drawn.",
                r.study
            )));
        } else if fig.is_file() {
            blocks.push(Block::Figure {
                svg: fig,
                caption: "Every feasible evaluated design (grey) and the Pareto set (orange): stable speed window width against the worst-case dynamic factor over it and against the band centre.".into(),
            });
        }
    }
    Some(Section {
        id: "robust".into(),
        title: "Robust design".into(),
        blocks,
    })
}

/// `lower` / `upper`.
fn side_name(s: crate::optimise::robust::Side) -> &'static str {
    match s {
        crate::optimise::robust::Side::Lower => "lower",
        crate::optimise::robust::Side::Upper => "upper",
    }
}
