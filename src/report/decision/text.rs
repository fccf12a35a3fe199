//! The record's words: the verdict lines (fitted to [`VERDICT_WORDS`]),
//! the design answer's statements for the findings, and the "how far to
//! trust this" warnings — every one from the record's own values.

use super::*;
use crate::optimise::robust::PROBE_SHARE;

/// How far to trust the answer: the stated mesh stiffness against ISO's
/// from the drawing, assumed inputs, ISO's resonance inside the required
/// window, mesh damping acting in the gap, edges not located, a search
/// that stopped at its budget or on its box's bound.
pub(super) fn warnings(
    d: &Decision,
    sets: &[ResultSet],
    robust: Option<&RobustReport>,
    sweep: Option<&[PointRow]>,
) -> Vec<String> {
    let mut out = vec![];
    // One answer per report: with more than one robust study in the
    // folder, say whose it is (the others' answers stand in their own
    // sections and may certify other windows).
    let certificates: Vec<&str> = sets
        .iter()
        .filter(|s| s.get::<RobustResults>().is_some())
        .map(|s| s.study())
        .collect();
    if let [first, rest @ ..] = certificates.as_slice() {
        if !rest.is_empty() {
            let (verb, own) = if rest.len() == 1 {
                ("certifies", "its own window in its section")
            } else {
                ("certify", "their own windows in their sections")
            };
            out.push(format!(
                "This folder holds {} robust studies; the answer above is {first}'s alone; {} {verb} {own} below, which may differ (report each robust study's folder on its own for one answer each).",
                certificates.len(),
                rest.join(", "),
            ));
        }
    }
    for s in sets {
        let p = s.parameters();
        if let (Some(g), Some(ph)) = (&p.gear, &p.physical) {
            let r = ph.mesh_stiffness_n_m / g.iso_mesh_stiffness_n_m;
            if r.is_finite() && !(0.8..=1.25).contains(&r) {
                let w = format!(
                    "The mesh stiffness used ({:.3e} N/m) is {}× ISO 6336's estimate from the drawing ({:.3e} N/m) in {}.",
                    ph.mesh_stiffness_n_m,
                    sig(r, 3),
                    g.iso_mesh_stiffness_n_m,
                    s.study()
                );
                if !out.contains(&w) {
                    out.push(w);
                }
            }
        }
    }
    let assumed: std::collections::BTreeSet<&str> = sets
        .iter()
        .flat_map(|s| s.parameters().assumed.iter().map(|(k, _)| k.as_str()))
        .collect();
    if !assumed.is_empty() {
        let list: Vec<&str> = assumed.iter().take(4).copied().collect();
        out.push(format!(
            "{} inputs are assumed, not given: {}{}.",
            assumed.len(),
            list.join(", "),
            if assumed.len() > 4 { ", ..." } else { "" }
        ));
    }
    let kv = sets
        .iter()
        .find_map(|s| s.parameters().gear.as_ref().and_then(|g| g.kv.as_ref()));
    if let (Some(kv), Some((lo, hi))) = (kv, d.required_rpm) {
        let n = kv.resonance_speed_rpm;
        if n >= lo && n <= hi {
            out.push(format!(
                "ISO 6336-1's main resonance n_E1 = {} rpm lies inside the required window.",
                rpm(n)
            ));
        }
    }
    if let Some(points) = sweep {
        let worst = points
            .iter()
            .filter_map(|p| p.point.gap_damping_share)
            .fold(0.0, f64::max);
        let flags = sets
            .iter()
            .find(|s| s.is_speed_sweep())
            .is_some_and(|s| s.parameters().model.flags_gap_damping());
        if flags && worst > crate::report::GAP_DAMPING_FLAG {
            out.push(format!(
                "Mesh damping acts with the teeth apart at up to {:.0} % of the static tooth force in the speed sweep: check with mesh.damping = \"contact\".",
                100.0 * worst
            ));
        }
    }
    let grid = d
        .safe
        .iter()
        .flat_map(|i| [&i.lower, &i.upper])
        .filter(|e| e.basis == EdgeBasis::GridCell)
        .count();
    if grid > 0 {
        out.push(format!(
            "{grid} edges of the safe speeds are known to their grid cell only (no located bifurcation in the cell)."
        ));
    }
    if let Some(r) = robust {
        // A robust.json written before the stopping rule was recorded has
        // particles 0: judged by its polish's end as recorded.
        let converged = r.stopping.converged
            || (r.stopping.particles == 0
                && r.termination.local.as_ref().is_some_and(|l| {
                    l.status == crate::optimise::search::StopReason::SolverConverged
                }));
        if !converged {
            out.push(format!(
                "The band search did not converge ({} designs evaluated; {}): the best band is the best evaluated, not a converged optimum.",
                r.evaluations,
                r.stopping.text()
            ));
        }
        if d.band.as_ref().is_some_and(|b| b.on_bound) {
            out.push(
                "The best band lies on a bound of the search box: the box limits the answer."
                    .into(),
            );
        }
    }
    out
}

/// Touching ranges merged (an avoid band beside a coexisting one is one
/// range to avoid).
fn merged(mut v: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, f64)> = vec![];
    for (a, b) in v {
        match out.last_mut() {
            Some(last) if a <= last.1 + 1e-6 => last.1 = last.1.max(b),
            _ => out.push((a, b)),
        }
    }
    out
}

/// The verdict lines (module docs): the fullest form that keeps to
/// [`VERDICT_WORDS`] words (fewer listed ranges, then no criterion).
pub(super) fn verdict_lines(d: &Decision) -> Vec<String> {
    // Shorter and shorter: fewer ranges listed, no criterion, no count of
    // the levers left to the findings, one lever.
    let forms = [
        (3, true, 2, true),
        (2, true, 2, true),
        (1, true, 2, true),
        (1, false, 2, true),
        (1, false, 2, false),
        (1, false, 1, false),
    ];
    let mut last = vec![];
    for (ranges, criterion, levers, tail) in forms {
        last = verdict_form(d, ranges, criterion, (levers, tail));
        if words(&last.join(" ")) <= VERDICT_WORDS {
            break;
        }
    }
    last
}

/// The verdict lines listing at most `ranges` ranges per statement, with
/// or without the criterion.
fn verdict_form(
    d: &Decision,
    ranges: usize,
    with_criterion: bool,
    levers: (usize, bool),
) -> Vec<String> {
    let mut lines = vec![];
    let safe: Vec<String> = d.safe.iter().map(|i| i.text(d.unit)).collect();
    let ends: Vec<&Edge> = d
        .safe
        .iter()
        .flat_map(|i| [&i.lower, &i.upper])
        .filter(|e| {
            matches!(
                e.basis,
                EdgeBasis::Bisection | EdgeBasis::Bifurcation | EdgeBasis::GridCell
            )
        })
        .collect();
    let located = ends
        .iter()
        .filter(|e| e.basis != EdgeBasis::GridCell)
        .count();
    let how = if d.required_rpm.is_some() {
        "every case and start tried".to_string()
    } else {
        let ways = match &d.sureness.one_way {
            Some(w) => format!("{w} only"),
            None => "both directions".to_string(),
        };
        if with_criterion {
            format!("the nominal pair, {ways} ({})", d.criterion)
        } else {
            format!("the nominal pair, {ways}")
        }
    };
    lines.push(if safe.is_empty() {
        format!("Safe speeds: none ({how}).")
    } else if d.safe.len() > ranges {
        format!(
            "Safe at {} and {} more ranges for {how}.",
            safe[..ranges].join(", "),
            safe.len() - ranges
        )
    } else {
        format!("Safe at {} for {how}.", safe.join(", "))
    });
    // The band, or what moves the failure.
    match &d.band {
        Some(b) if b.recommended => lines.push(format!(
            "Specify {}{}.",
            b.text,
            b.iso_minimum_um
                .map(|m| format!(" (ISO/TR 10064-2 minimum {m:.0} µm)"))
                .unwrap_or_default()
        )),
        Some(b) => {
            let (lo, hi) = d.required_rpm.unwrap_or((0.0, 0.0));
            lines.push(format!(
                "No {} band in {} holds {}; {}.",
                key_words(&b.key),
                range_words(&b.key, b.searched),
                rpm_range((lo, hi)),
                lever_words(&d.levers, levers)
            ));
        }
        None => {}
    }
    if let Some(f) = &d.failure {
        lines.push(format!("Avoid from {} rpm: {}.", rpm(f.rpm), f.short));
    } else if d.required_rpm.is_none() {
        let u = d.unit;
        let both = d
            .chart
            .iter()
            .find(|r| r.label == "nominal: both directions")
            .or_else(|| d.chart.first());
        let of = |want: &dyn Fn(Verdict) -> bool| -> Vec<String> {
            both.map(|r| {
                merged(
                    r.bands
                        .iter()
                        .filter(|b| want(b.2))
                        .map(|b| (b.0, b.1))
                        .collect(),
                )
                .into_iter()
                .map(|x| u.range(x))
                .collect()
            })
            .unwrap_or_default()
        };
        let avoid = of(&|v| v == Verdict::Avoid);
        let coexist = of(&|v| v == Verdict::Coexisting);
        let heavy = of(&|v| v == Verdict::Overloaded);
        let list = |v: &[String]| {
            let more = v.len().saturating_sub(ranges);
            v[..v.len().min(ranges)].join(", ")
                + &if more > 0 {
                    format!(" and {more} more")
                } else {
                    String::new()
                }
        };
        let mut parts = vec![];
        if !avoid.is_empty() {
            parts.push(format!("{} (not periodic)", list(&avoid)));
        }
        if !coexist.is_empty() {
            parts.push(format!("coexisting attractors at {}", list(&coexist)));
        }
        if !heavy.is_empty() {
            let what = if d.criterion.contains("ISO 6336") {
                "failing the rating at"
            } else {
                "overloaded at"
            };
            parts.push(format!("{what} {}", list(&heavy)));
        }
        if !parts.is_empty() {
            lines.push(format!("Avoid {}.", parts.join("; ")));
        }
    }
    let s = &d.sureness;
    let margin = match s.margin_rpm {
        Some(m) if m < 0.0 => format!("; a failure {} rpm inside the required window", rpm(-m)),
        Some(m) => format!(
            "; the nearest failure {} rpm beyond the required window",
            rpm(m)
        ),
        None => String::new(),
    };
    let cases = if d.required_rpm.is_some() {
        format!("{} cases x {} starts per speed", s.cases, s.starts)
    } else {
        match &s.one_way {
            Some(w) => format!("the nominal pair, one start per speed ({w} only)"),
            None => "the nominal pair, one start per speed each way".into(),
        }
    };
    let tol = match d.unit {
        SpeedUnit::Rpm => d.unit.value(s.edge_tolerance_rpm.max(1.0)),
        SpeedUnit::Omega => d.unit.value(s.edge_tolerance_rpm),
    };
    let edges = if located == ends.len() {
        format!("edges located to {tol}")
    } else {
        format!(
            "{located} of {} edges located, the rest to the grid (±{tol})",
            ends.len()
        )
    };
    lines.push(format!(
        "How sure: {cases}, speeds every {}, {edges}{margin}.",
        d.unit.value(s.speed_step_rpm)
    ));
    lines
}

/// What the levers do, in the verdict's few words: the two that move the
/// failure most (design variables first at equal effect), each with its
/// failure speeds; "does not move it" for a lever within the tolerance.
fn lever_words(levers: &[Lever], (shown, tail): (usize, bool)) -> String {
    if levers.is_empty() {
        return "no lever was tried".into();
    }
    let mut order: Vec<&Lever> = levers.iter().collect();
    order.sort_by(|a, b| {
        b.span_rpm
            .total_cmp(&a.span_rpm)
            .then((a.role != "design").cmp(&(b.role != "design")))
    });
    // The strongest lever, then the strongest design variable (the band's
    // question: does the specified quantity control the failure?), else
    // the next strongest.
    let second = order[1..]
        .iter()
        .position(|l| l.role == "design")
        .filter(|_| order[0].role != "design")
        .map_or(1, |k| k + 1);
    let chosen: Vec<&Lever> = std::iter::once(order[0])
        .chain(order.get(second).copied())
        .take(shown.max(1))
        .collect();
    let parts: Vec<String> = chosen
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let name = match l.role.as_str() {
                "design" => key_words(&l.key),
                "probe" => format!("{} (±{:.0} %)", key_words(&l.key), 100.0 * PROBE_SHARE),
                _ => format!("{} (uncertain)", key_words(&l.key)),
            };
            match (l.moves, k) {
                (true, 0) => format!("the failure moves {} with {name}", failure_range(l)),
                (true, _) => format!("{} with {name}", failure_range(l)),
                (false, _) => format!("{name} does not move it"),
            }
        })
        .collect();
    let more = order.len().saturating_sub(chosen.len());
    let tail = if tail && more > 0 {
        format!(" ({more} more levers in the findings)")
    } else {
        String::new()
    };
    parts.join(", ") + &tail
}

/// A lever's failure speeds, as a range.
fn failure_range(l: &Lever) -> String {
    let v: Vec<f64> = l.failure_rpm.iter().flatten().copied().collect();
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let beyond = l.failure_rpm.iter().any(Option::is_none);
    match (v.is_empty(), beyond) {
        (true, _) => "beyond the scanned range".into(),
        (false, true) => format!("{} rpm or beyond the scan", rpm(lo)),
        (false, false) => rpm_range((lo, hi)),
    }
}

/// The number of words of a text (whitespace separated).
pub fn words(text: &str) -> usize {
    text.split_whitespace().count()
}

impl Decision {
    /// What the design boundaries do to the edges of the safe speeds, one
    /// statement per edge a boundary curve passes through.
    pub fn boundary_statements(&self) -> Vec<String> {
        let mut out = vec![];
        for m in &self.boundaries {
            let ends: Vec<String> = m
                .ends
                .iter()
                .map(|e| {
                    format!(
                        "{} at {} {}{}",
                        self.unit.value(e.speed),
                        key_words(&m.key),
                        value_words(&m.key, e.value),
                        match e.special.as_deref() {
                            Some("cusp") => {
                                " (a cusp: there it meets the other fold and the jump vanishes)"
                                    .to_string()
                            }
                            Some(s) => format!(" (a {s} point)"),
                            None => e
                                .stopped
                                .as_ref()
                                .map(|w| format!(" (where the trace stopped: {w})"))
                                .unwrap_or_default(),
                        }
                    )
                })
                .collect();
            let lo = m.ends.iter().map(|e| e.value).fold(m.at, f64::min);
            let hi = m.ends.iter().map(|e| e.value).fold(m.at, f64::max);
            out.push(if m.moves {
            format!(
                "Boundary: the {} at {} that ends safe speeds moves to {} ({} at {} {}; design boundaries, {}).",
                m.kind,
                self.unit.value(m.edge),
                ends.join(" and to "),
                self.unit.value(m.edge),
                key_words(&m.key),
                value_words(&m.key, m.at),
                m.study
            )
        } else {
            format!(
                "Boundary: the {} at {} that ends safe speeds does not move over {} {} (design boundaries, {}): that parameter does not control it.",
                m.kind,
                self.unit.value(m.edge),
                key_words(&m.key),
                range_words(&m.key, (lo, hi)),
                m.study
            )
        });
        }
        out
    }

    /// The design answer's statements for the findings (each from this
    /// record only): the certified speeds with their edges, the band (or
    /// why none), what fails beyond, every lever's computed effect.
    pub fn statements(&self) -> Vec<String> {
        let mut out = vec![];
        for i in &self.safe {
            let edge = |e: &Edge| match e.basis {
                EdgeBasis::Bisection | EdgeBasis::Bifurcation => format!(
                    "{} rpm ({}, to {} rpm; beyond: {})",
                    rpm(e.rpm),
                    e.evidence,
                    rpm(e.tolerance_rpm.max(1.0)),
                    e.limit
                ),
                EdgeBasis::GridCell => format!(
                    "{} rpm ± {} rpm ({})",
                    rpm(e.rpm),
                    rpm(e.tolerance_rpm),
                    e.evidence
                ),
                EdgeBasis::WindowEnd | EdgeBasis::ScanEnd => {
                    format!("{} rpm ({})", rpm(e.rpm), e.limit)
                }
            };
            out.push(format!(
                "Certified safe ({}): {} — lower end {}, upper end {}.",
                self.criterion,
                i.text(self.unit),
                edge(&i.lower),
                edge(&i.upper)
            ));
        }
        if let (Some((lo, hi)), Some(covers)) = (self.required_rpm, self.covers_required) {
            out.push(if covers {
                format!("The required window {} is certified.", rpm_range((lo, hi)))
            } else {
                format!(
                    "The required window {} is not certified: {}.",
                    rpm_range((lo, hi)),
                    match self.safe.first() {
                        Some(i) => format!("the certified part is {}", i.text(self.unit)),
                        None => "no part of it holds".into(),
                    }
                )
            });
        }
        if let Some(b) = &self.band {
            let minimum = b
                .iso_minimum_um
                .map(|m| format!("; ISO/TR 10064-2 minimum {m:.0} µm"))
                .unwrap_or_default();
            let bound = if b.on_bound {
                format!(
                    "; it lies on a bound of the search box {} (the answer's limit)",
                    range_words(&b.key, b.searched)
                )
            } else {
                String::new()
            };
            let tie = (b.ties > 0).then(|| {
                format!(
                    "{} of the {} bands searched tie at worst-case dynamic factor {} (within {})",
                    b.ties + 1,
                    b.searched_designs,
                    sig(b.worst_dynamic_factor, 3),
                    crate::optimise::robust::DYNAMIC_FACTOR_TIE
                )
            });
            out.push(match (b.recommended, tie) {
                (true, None) => format!("Specify {}{minimum}{bound}.", b.text),
                (true, Some(tie)) => format!(
                    "Specify {}{minimum}{bound}; {tie}: the others hold the search's checks as well as it does.",
                    b.text
                ),
                (false, None) => format!(
                    "No band of {} in {} keeps the required window; the best found, {}, is not a recommendation{minimum}{bound}.",
                    key_words(&b.key),
                    range_words(&b.key, b.searched),
                    b.text
                ),
                // A tie has no winner: the band listed is one of them, and
                // the worst case does not tell them apart.
                (false, Some(tie)) => format!(
                    "No band of {} in {} keeps the required window: {tie}, a tie with no winner — {} is listed only as the first of them, not a recommendation{minimum}{bound}.",
                    key_words(&b.key),
                    range_words(&b.key, b.searched),
                    b.text
                ),
            });
        }
        if let Some(f) = &self.failure {
            let case: Vec<String> = f
                .case
                .iter()
                .map(|(k, v)| format!("{} {}", key_words(k), value_words(k, *v)))
                .collect();
            out.push(format!(
                "Beyond: from {} rpm {} (case: {}).",
                rpm(f.rpm),
                f.mechanism,
                case.join(", ")
            ));
        }
        out.extend(self.boundary_statements());
        for l in &self.levers {
            let at = lever_value_text(&l.values, &l.failure_rpm, |v| value_words(&l.key, v));
            out.push(format!(
                "Lever {} ({}): failure speed {}; {}.",
                key_words(&l.key),
                match l.role.as_str() {
                    "design" => "design variable".to_string(),
                    "probe" => format!(
                        "a study input probed at ±{:.0} %, not declared uncertain",
                        100.0 * PROBE_SHARE
                    ),
                    _ => "uncertain input, not a choice".to_string(),
                },
                at,
                if l.moves {
                    format!("moves it by {} rpm", rpm(l.span_rpm))
                } else {
                    format!(
                        "does not move it (within {} rpm)",
                        rpm(2.0 * self.sureness.edge_tolerance_rpm)
                    )
                }
            ));
        }
        out
    }
}

/// A lever's failure speed at each of its values ("305 µm → 3,810 rpm,
/// ..."), each value as `value` writes it.
pub fn lever_value_text(
    values: &[f64],
    failure_rpm: &[Option<f64>],
    value: impl Fn(f64) -> String,
) -> String {
    values
        .iter()
        .zip(failure_rpm)
        .map(|(v, f)| {
            format!(
                "{} → {}",
                value(*v),
                f.map_or_else(
                    || "holds to the scan end".into(),
                    |x| format!("{} rpm", rpm(x))
                )
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}
