//! The design section: the recommended design of an optimisation, its
//! scores and re-verification, and the stable design windows.

use crate::optimise::VerifiedInterval;
use crate::report::content::OptimiseResults;
use crate::report::format::{opt, rpm, sig};
use crate::report::render::{Block, Section, TableRow};
use crate::report::ResultSet;

fn interval_rows(list: &[VerifiedInterval], prefix: &str) -> Vec<TableRow> {
    list.iter()
        .map(|iv| {
            let tb = iv
                .total_backlash_um
                .map(|(a, b)| format!(" (2b = {a:.0}–{b:.0} µm)"))
                .unwrap_or_default();
            let i = &iv.interval;
            (
                vec![
                    prefix.to_string(),
                    format!("{}–{}{tb}", sig(i.from, 3), sig(i.to, 3)),
                    opt(i.margin, |m| sig(m, 2)),
                    sig(i.resolution, 2),
                    iv.status.to_string(),
                ],
                vec![("data-status".into(), iv.status.to_string())],
            )
        })
        .collect()
}

/// The recommended design and the stable windows.
pub(in crate::report) fn design(sets: &[ResultSet]) -> Option<Section> {
    let (set, b, w) = sets
        .iter()
        .find_map(|s| s.get::<OptimiseResults>().map(|o| (s, &o.best, &o.windows)))?;
    let d = &b.design;
    let m = &b.scored.metrics;
    let mut rows = vec![];
    for (k, v) in &d.values {
        let shown = if k == "mesh.half_backlash_mm" {
            format!("{v:.4} mm (2b = {:.1} µm)", 2e3 * v)
        } else {
            sig(*v, 4)
        };
        rows.push((vec![k.to_string(), shown], vec![]));
    }
    rows.push((
        vec![
            "speed window".into(),
            format!(
                "{}–{} rpm (Omega {:.3}–{:.3})",
                rpm(d.rpm_lo),
                rpm(d.rpm_hi),
                d.omega_lo,
                d.omega_hi
            ),
        ],
        vec![],
    ));
    for (name, v, digits) in [
        ("largest LLE (per tau)", m.max_lle, 3),
        ("non-periodic fraction", m.nonperiodic_fraction, 2),
        ("max dynamic factor", m.max_dynamic_factor, 3),
        ("RMS dynamic factor", m.rms_dynamic_factor, 3),
        ("mean contact-loss fraction", m.contact_loss_fraction, 2),
    ] {
        rows.push((vec![name.into(), sig(v, digits)], vec![]));
    }
    rows.push((
        vec![
            "objective (re-simulated)".into(),
            format!(
                "{} ({})",
                sig(b.scored.objective, 5),
                sig(b.resimulated_objective, 5)
            ),
        ],
        vec![],
    ));
    rows.push((
        vec![
            "re-verification".into(),
            format!(
                "{} ({} speeds, equilibrium and kicked starts)",
                b.status, b.verification.speeds
            ),
        ],
        vec![],
    ));
    rows.push((
        vec![
            "evaluations".into(),
            format!("{} distinct ({} from cache)", b.evaluations, b.cache_hits),
        ],
        vec![],
    ));
    if let Some(mb) = &b.settings.min_backlash {
        rows.push((
            vec![
                "constraint: least backlash 2b".into(),
                format!(
                    "{:.1} µm ({}){}",
                    mb.total_um,
                    mb.source,
                    mb.raised_bound
                        .map(|(from, to)| format!(
                            "; the backlash variable's lower bound raised from {} to {}",
                            sig(from, 4),
                            sig(to, 4)
                        ))
                        .unwrap_or_default()
                ),
            ],
            vec![],
        ));
    }
    let mut blocks = vec![
        Block::Para("Best design of the plain search (every design variable a free choice, the nominal parameters, one start per speed), its scores over its speed window and its re-verification:".into()),
        Block::Table {
            header: vec!["quantity".into(), "value".into()],
            rows,
            row_class: "design".into(),
        },
    ];
    let mut irows = vec![];
    for v in &w.variables {
        irows.extend(interval_rows(
            &v.intervals,
            &format!("{} (others at best)", v.key),
        ));
    }
    if let Some(map) = &w.map {
        for row in &map.rows {
            irows.extend(interval_rows(
                &row.intervals,
                &format!("{} at {} = {}", map.x_key, map.y_key, sig(row.y, 3)),
            ));
        }
    }
    let seen: Vec<String> = w
        .evaluated
        .iter()
        .filter_map(|e| {
            Some(format!(
                "{}: {}–{} over {} stable evaluated designs",
                e.key,
                sig(e.min?, 3),
                sig(e.max?, 3),
                e.stable_designs
            ))
        })
        .collect();
    if !seen.is_empty() {
        blocks.push(Block::Para(format!(
            "What the search itself saw (each design on its own speed window, not re-verified): {}.",
            seen.join("; ")
        )));
    }
    blocks.push(Block::Para("Stable design windows: ranges over which the whole speed window stays periodic within the load limit; margin = distance of the best design to the nearer end; each window re-verified at both ends and the middle on a finer speed grid and from a kicked start.".into()));
    blocks.push(Block::Table {
        header: vec![
            "variable".into(),
            "stable range".into(),
            "margin".into(),
            "grid resolution".into(),
            "status".into(),
        ],
        rows: irows,
        row_class: "window".into(),
    });
    blocks.extend(Block::figures_in(
        &set.dir,
        &[
            (
                "designs_map.svg",
                "Evaluated designs over the coarse stability map at the best speed window.".into(),
            ),
            (
                "convergence.svg",
                "Objective of every evaluated design and the best so far.".into(),
            ),
        ],
    ));
    Some(Section {
        id: "design".into(),
        title: "Design windows and the plain optimiser's best design".into(),
        blocks,
    })
}
