//! The bifurcation points section: the continuations' bifurcation tables,
//! branch lists and branch figures (over a speed sweep's Poincaré points of
//! the same pair when the report has one).

use crate::continuation::BifurcationKind;
use crate::report::content::ContinuationResults;
use crate::report::format::{rpm, sig};
use crate::report::render::{Block, Section};
use crate::report::ResultSet;
use crate::study::Knob;
use std::path::Path;

/// The continued branches over a speed sweep's Poincaré cloud of the same
/// pair in the same report, written into `dir/report_points/`.
fn overlay(
    dir: &Path,
    set: &ResultSet,
    c: &crate::results::continuation::ContinuationReport,
    sets: &[ResultSet],
) -> Option<std::path::PathBuf> {
    use crate::results::continuation::{branch_figure, BranchRow};
    use crate::results::sweep::BifurcationRow;
    if !c.spec.param.is_speed() {
        return None;
    }
    let groups = &set.parameters().dimensionless;
    let sweep = sets
        .iter()
        .find(|s| s.is_speed_sweep() && &s.parameters().dimensionless == groups)?;
    let (sum, _) = sweep.sweep()?;
    let per_rpm = groups.scale.as_ref().map(|s| s.rpm_per_omega());
    let omega_of = |v: f64| match sum.sweep.axis.param {
        Knob::Rpm => per_rpm.map(|r| v / r),
        _ => Some(v),
    };
    let to_param = |w: f64| match c.spec.param {
        Knob::Rpm => per_rpm.map(|r| w * r),
        _ => Some(w),
    };
    let cloud: Vec<(f64, f64)> =
        crate::results::read_csv::<BifurcationRow>(&sweep.dir.join("bifurcation.csv"))
            .ok()?
            .iter()
            .filter_map(|r| Some((to_param(omega_of(r.value)?)?, r.x)))
            .collect();
    let rows: &[BranchRow] = &set.get::<ContinuationResults>()?.1;
    let title = format!("{} over the Poincaré points of {}", c.study, sum.study);
    let axis = crate::results::axes::XAxis::of(&c.spec.param, per_rpm);
    let fig = branch_figure(&title, c, rows, &cloud, &axis);
    let out = dir.join("report_points");
    std::fs::create_dir_all(&out).ok()?;
    let stem = out.join(format!("{}-over-{}", c.study, sum.study).replace(['/', ' '], "_"));
    crate::plot::write_figure(&stem, &fig).ok()?;
    Some(stem.with_extension("svg"))
}

/// The continuations: the bifurcation table and the branch figure (over a
/// speed sweep's Poincaré points when the report has one of the same pair).
pub(in crate::report) fn continuation(dir: &Path, sets: &[ResultSet]) -> Option<Section> {
    let studies: Vec<(
        &ResultSet,
        &crate::results::continuation::ContinuationReport,
    )> = sets
        .iter()
        .filter_map(|s| s.get::<ContinuationResults>().map(|c| (s, &c.0)))
        .collect();
    if studies.is_empty() {
        return None;
    }
    let mut blocks = vec![];
    for (set, c) in studies {
        blocks.push(Block::Para(format!(
            "{}: {} branch(es) of periodic orbits continued over {} = {} .. {}; {} bifurcation(s) located (to {:.0e} in the parameter){}, multipliers from the monodromy of each orbit.",
            set.rel,
            c.branches.len(),
            c.spec.param.name(),
            sig(c.spec.from, 4),
            sig(c.spec.to, 4),
            c.bifurcations.iter().filter(|b| b.located).count(),
            1e-8,
            match c.bifurcations.iter().filter(|b| !b.located).count() {
                0 => String::new(),
                n => format!(
                    "; {n} detected but NOT located (the corrector failed inside their bracket; the table gives the bracket, refine `solver.min_steps_per_period` to locate them)"
                ),
            }
        )));
        // The continued parameter gets its own column only when it is not
        // a speed: over Omega (or rpm) its located value is the Omega (rpm)
        // column, to the parameter's tolerance.
        let speed = c.spec.param.is_speed();
        let rows = c
            .bifurcations
            .iter()
            .enumerate()
            .map(|(k, b)| {
                let mu = critical_multiplier(&b.kind, &b.multipliers)
                    .map(|m| format!("{:.4}{:+.4}i", m[0], m[1]))
                    .unwrap_or_default();
                let located = |v: String| {
                    if b.located {
                        v
                    } else {
                        format!("{v} ± {} (not located)", sig(0.5 * b.bracket, 2))
                    }
                };
                let mut cells = vec![(k + 1).to_string(), b.kind.name().to_string()];
                if !speed {
                    cells.push(located(sig(b.value, 8)));
                }
                cells.push(match c.spec.param {
                    Knob::Omega => located(sig(b.omega, 8)),
                    _ => sig(b.omega, 6),
                });
                cells.extend([
                    b.rpm.map(rpm).unwrap_or_else(|| "–".into()),
                    b.period.to_string(),
                    b.branch.to_string(),
                    mu,
                    b.meaning.clone(),
                ]);
                (cells, vec![("data-kind".into(), b.kind.name().to_string())])
            })
            .collect();
        let mut header = vec!["#".to_string(), "bifurcation".to_string()];
        if !speed {
            header.push(c.param_label.clone());
        }
        header.extend(
            [
                "Omega",
                "rpm",
                "period",
                "branch",
                "critical multiplier",
                "meaning",
            ]
            .map(String::from),
        );
        blocks.push(Block::Table {
            header,
            rows,
            row_class: "bifurcation".into(),
        });
        let ends: Vec<String> = c
            .branches
            .iter()
            .map(|b| {
                format!(
                    "branch {} (period {}{}): {} points, {:.0} % stable, {}",
                    b.id,
                    b.period,
                    b.parent
                        .map(|p| format!(", from branch {p}"))
                        .unwrap_or_default(),
                    b.points,
                    100.0 * b.stable_fraction,
                    match &b.end {
                        crate::continuation::BranchEnd::LeftRange { at } =>
                            format!("left the range at {}", sig(*at, 6)),
                        crate::continuation::BranchEnd::Merged { at } =>
                            format!("merged with the period-n branch at {}", sig(*at, 8)),
                        e => e.to_string(),
                    }
                )
            })
            .chain(c.notes.iter().map(|n| format!("note: {n}")))
            .collect();
        blocks.push(Block::Bullets(ends));
        let fig = overlay(dir, set, c, sets).unwrap_or_else(|| set.dir.join("branches.svg"));
        if fig.is_file() {
            blocks.push(Block::Figure {
                svg: fig,
                caption: "Continued branches: X at the Poincaré section, one colour per period, stable parts solid, unstable parts dashed, bifurcations as markers (F fold, PD period doubling, NS Neimark-Sacker, G grazing; numbered as in the table above when there are many), over the speed sweep's Poincaré points (grey) when the report has one.".into(),
            });
        }
    }
    Some(Section {
        id: "bifurcations".into(),
        title: "Bifurcation points".into(),
        blocks,
    })
}

/// The multiplier that makes the bifurcation what it is: nearest +1 at a
/// fold, nearest −1 at a period doubling, the complex pair's member nearest
/// the unit circle at a Neimark–Sacker point; at a grazing (no multiplier
/// crosses) the largest in modulus. `[re, im]`.
fn critical_multiplier(kind: &BifurcationKind, mus: &[[f64; 2]]) -> Option<[f64; 2]> {
    let modulus = |m: &[f64; 2]| m[0].hypot(m[1]);
    let nearest = |f: &dyn Fn(&[f64; 2]) -> f64| {
        mus.iter()
            .filter(|m| {
                !matches!(kind, BifurcationKind::NeimarkSacker { .. }) || m[1].abs() > 1e-12
            })
            .min_by(|a, b| f(a).total_cmp(&f(b)))
            .copied()
    };
    match kind {
        BifurcationKind::Fold => nearest(&|m| (m[0] - 1.0).hypot(m[1])),
        BifurcationKind::PeriodDoubling => nearest(&|m| (m[0] + 1.0).hypot(m[1])),
        BifurcationKind::NeimarkSacker { .. } => nearest(&|m| (modulus(m) - 1.0).abs()),
        BifurcationKind::Grazing { .. } => nearest(&|m| -modulus(m)),
    }
}
