//! Observations as written: speeds (rpm or Omega), the regime table and
//! steady points (from the section, a TOML file or a CSV file), each
//! checked with the file, the line and the accepted range.

use super::*;

/// Omega of a speed given as rpm or Omega (exactly one), in the study's
/// accepted range.
pub(super) fn speed(
    at: &At<'_>,
    key: &str,
    rpm: Option<f64>,
    omega: Option<f64>,
    per: Option<f64>,
) -> Result<f64, StudyError> {
    let (lo, hi) = (OMEGA_MIN, OMEGA_MAX);
    match (rpm, omega) {
        (Some(_), Some(_)) => Err(at.err(key, "give the speed in rpm or as Omega, not both")),
        (None, None) => Err(at.err(key, "no speed: give `rpm` or `omega`")),
        (None, Some(w)) if w.is_finite() && (lo..=hi).contains(&w) => Ok(w),
        (None, Some(w)) => Err(at.range(key, "Omega", w, format!("{lo} <= value <= {hi}"))),
        (Some(r), None) => {
            let per = per.ok_or_else(|| {
                at.err(key, "a speed in rpm needs physical scales; this dimensionless study has none: give `omega`")
            })?;
            if r.is_finite() && (lo * per..=hi * per).contains(&r) {
                Ok(r / per)
            } else {
                Err(at.range(
                    key,
                    "pinion speed (rpm)",
                    r,
                    format!(
                        "{} <= value <= {}",
                        crate::study::case::inward(lo * per, true),
                        crate::study::case::inward(hi * per, false)
                    ),
                ))
            }
        }
    }
}

pub(super) fn regimes(
    at: &At<'_>,
    prefix: &str,
    raw: &[RawRegime],
    per: Option<f64>,
    default: &[Way],
    max_period: usize,
) -> Result<Vec<Regime>, StudyError> {
    let mut out: Vec<(usize, Regime)> = vec![];
    for (i, r) in raw.iter().enumerate() {
        let key = format!("{prefix}regime[{i}]");
        let lo = speed(at, &format!("{key}.from"), r.from_rpm, r.from_omega, per)?;
        let hi = speed(at, &format!("{key}.to"), r.to_rpm, r.to_omega, per)?;
        if lo >= hi {
            return Err(at.err(
                &key,
                format!("the interval runs from Omega {lo} to {hi}: accepted from < to"),
            ));
        }
        let class = Observed::parse(&r.class).ok_or_else(|| {
            at.err(
                &format!("{key}.class"),
                format!("`{}` is no motion class; accepted: {CLASS_NAMES}", r.class),
            )
        })?;
        if let Observed::Period(n) = class {
            // The model never reports a period above max_period, so such an
            // observation could only ever disagree: a silent, unfittable
            // penalty.
            if n > max_period {
                return Err(at.err(
                    &format!("{key}.class"),
                    format!("`{}`: the model's classes stop at classify.max_period = {max_period}; accepted: period-1 .. period-{max_period}, period-n, quasi-periodic, chaotic, not periodic (or raise classify.max_period)", r.class.trim()),
                ));
            }
        }
        let directions = match &r.direction {
            None => default.to_vec(),
            Some(d) => Way::parse_many(d).ok_or_else(|| {
                at.err(
                    &format!("{key}.direction"),
                    format!("`{d}`: accepted up, down or both"),
                )
            })?,
        };
        for direction in directions {
            out.push((
                i,
                Regime {
                    from_omega: lo,
                    to_omega: hi,
                    class,
                    direction,
                },
            ));
        }
    }
    // Intervals of one direction must not overlap (one class per speed).
    for way in [Way::Up, Way::Down] {
        let mut of: Vec<&(usize, Regime)> =
            out.iter().filter(|(_, r)| r.direction == way).collect();
        of.sort_by(|a, b| a.1.from_omega.total_cmp(&b.1.from_omega));
        for w in of.windows(2) {
            if w[1].1.from_omega < w[0].1.to_omega {
                return Err(at.err(
                    &format!("{prefix}regime[{}]", w[1].0),
                    format!(
                        "it overlaps regime[{}] (Omega {} .. {} and {} .. {}, direction {:?}): accepted intervals that do not overlap",
                        w[0].0, w[0].1.from_omega, w[0].1.to_omega, w[1].1.from_omega, w[1].1.to_omega, way
                    ),
                ));
            }
        }
    }
    Ok(out.into_iter().map(|(_, r)| r).collect())
}

pub(super) fn amplitude(
    at: &At<'_>,
    key: &str,
    what: &str,
    v: Option<f64>,
) -> Result<Option<f64>, StudyError> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => {
            Err(at.range(key, what, x, "a finite value > 0".into()))
        }
        v => Ok(v),
    }
}

pub(super) fn points(
    at: &At<'_>,
    prefix: &str,
    raw: &[RawPoint],
    per: Option<f64>,
    physical: bool,
) -> Result<Vec<SteadyPoint>, StudyError> {
    let mut out = vec![];
    for (i, p) in raw.iter().enumerate() {
        let key = format!("{prefix}point[{i}]");
        let omega = speed(at, &key, p.rpm, p.omega, per)?;
        let df = amplitude(
            at,
            &format!("{key}.dynamic_factor"),
            "dynamic factor",
            p.dynamic_factor,
        )?;
        let um = amplitude(
            at,
            &format!("{key}.rms_dte_um"),
            "RMS transmission error (um)",
            p.rms_dte_um,
        )?;
        let dim = amplitude(
            at,
            &format!("{key}.rms_dte"),
            "RMS transmission error (units of b)",
            p.rms_dte,
        )?;
        if um.is_some() && dim.is_some() {
            return Err(at.err(&key, "give `rms_dte_um` or `rms_dte`, not both"));
        }
        let raw_um = [p.order1_um, p.order2_um, p.order3_um];
        let raw_b = [p.order1, p.order2, p.order3];
        let mut orders_um = [None; MESH_ORDERS];
        let mut orders = [None; MESH_ORDERS];
        for n in 0..MESH_ORDERS {
            let what = format!("amplitude of mesh order {}", n + 1);
            orders_um[n] = amplitude(
                at,
                &format!("{key}.order{}_um", n + 1),
                &format!("{what} (um)"),
                raw_um[n],
            )?;
            orders[n] = amplitude(
                at,
                &format!("{key}.order{}", n + 1),
                &format!("{what} (units of b)"),
                raw_b[n],
            )?;
            if orders_um[n].is_some() && orders[n].is_some() {
                return Err(at.err(
                    &key,
                    format!("give `order{0}_um` or `order{0}`, not both", n + 1),
                ));
            }
            if orders_um[n].is_some() && !physical {
                return Err(at.err(
                    &format!("{key}.order{}_um", n + 1),
                    format!("um need physical scales; this dimensionless study has none: give `order{}` (units of b)", n + 1),
                ));
            }
        }
        if um.is_some() && !physical {
            return Err(at.err(&format!("{key}.rms_dte_um"), "um need physical scales; this dimensionless study has none: give `rms_dte` (units of b)"));
        }
        let any_order = orders_um.iter().chain(&orders).any(Option::is_some);
        if df.is_none() && um.is_none() && dim.is_none() && !any_order {
            return Err(at.err(
                &key,
                "nothing observed: give `dynamic_factor`, `rms_dte_um` and/or `order1_um` .. `order3_um`",
            ));
        }
        out.push(SteadyPoint {
            omega,
            dynamic_factor: df,
            rms_dte_um: um,
            rms_dte: dim,
            orders_um,
            orders,
        });
    }
    Ok(out)
}

/// Steady points from a CSV file: a header naming `rpm` or `omega` and
/// `dynamic_factor` and/or `rms_dte_um` / `rms_dte`, a row per point.
pub(super) fn csv_points(path: &Path, file: &str) -> Result<Vec<(usize, RawPoint)>, StudyError> {
    let text = crate::calibrate::campbell::read_csv(path, file, "the observations file", 16 << 20)?;
    let bad = |line: usize, m: String| crate::calibrate::campbell::at_line(file, line, m);
    let mut lines = crate::calibrate::campbell::csv_lines(&text);
    let Some((h, header)) = lines.next() else {
        return Err(bad(1, "no header (the file is empty or only comments); accepted: a header (rpm or omega, dynamic_factor, rms_dte_um, rms_dte, order1_um .. order3_um, order1 .. order3) and a row per point".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    const COLUMNS: [&str; 11] = [
        "rpm",
        "omega",
        "dynamic_factor",
        "rms_dte_um",
        "rms_dte",
        "order1_um",
        "order2_um",
        "order3_um",
        "order1",
        "order2",
        "order3",
    ];
    if let Some((i, n)) = names
        .iter()
        .enumerate()
        .find(|(i, n)| names[..*i].contains(n))
    {
        return Err(bad(
            h,
            format!(
                "column `{n}` is there twice (column {}): accepted each column once",
                i + 1
            ),
        ));
    }
    if names.contains(&"rpm") && names.contains(&"omega") {
        return Err(bad(
            h,
            "columns `rpm` and `omega` both: accepted one speed column".into(),
        ));
    }
    if let Some(n) = names.iter().find(|n| !COLUMNS.contains(n)) {
        return Err(bad(
            h,
            format!("unknown column `{n}`; accepted: {}", COLUMNS.join(", ")),
        ));
    }
    let mut out = vec![];
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(bad(
                i,
                format!(
                    "{} cells, the header has {}: accepted rows of the header's length",
                    cells.len(),
                    names.len()
                ),
            ));
        }
        let mut p = RawPoint::default();
        for (n, c) in names.iter().zip(&cells) {
            if c.is_empty() {
                continue;
            }
            let v: f64 = c
                .parse()
                .map_err(|_| bad(i, format!("`{c}` in column `{n}` is not a number")))?;
            if !v.is_finite() {
                return Err(bad(
                    i,
                    format!("`{c}` in column `{n}`: accepted finite numbers"),
                ));
            }
            let slot = match *n {
                "rpm" => &mut p.rpm,
                "omega" => &mut p.omega,
                "dynamic_factor" => &mut p.dynamic_factor,
                "rms_dte_um" => &mut p.rms_dte_um,
                "rms_dte" => &mut p.rms_dte,
                "order1_um" => &mut p.order1_um,
                "order2_um" => &mut p.order2_um,
                "order3_um" => &mut p.order3_um,
                "order1" => &mut p.order1,
                "order2" => &mut p.order2,
                _ => &mut p.order3,
            };
            *slot = Some(v);
        }
        out.push((i, p));
    }
    if out.is_empty() {
        // A header alone would add nothing to the fit without a word.
        return Err(bad(
            h,
            "a header and no rows: accepted a header and at least one row per point".into(),
        ));
    }
    Ok(out)
}

/// The observations of a TOML file (`[[regime]]`, `[[point]]`) or a CSV
/// file of steady points.
pub(super) fn observations_file(
    path: &Path,
    file: &str,
    per: Option<f64>,
    physical: bool,
    way: &[Way],
    max_period: usize,
) -> Result<(Vec<Regime>, Vec<SteadyPoint>), StudyError> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
    {
        let doc = Document::from_source("", file)?;
        let at = At { doc: &doc };
        let mut pts = vec![];
        // Each row is checked as a point; its error names the row's line.
        for (line, p) in csv_points(path, file)? {
            let mut one =
                points(&at, "", std::slice::from_ref(&p), per, physical).map_err(|mut e| {
                    e.location = Box::new(crate::study::Location {
                        origin: crate::study::Origin::File {
                            path: file.into(),
                            line: Some(line),
                        },
                        key: None,
                    });
                    e
                })?;
            pts.append(&mut one);
        }
        return Ok((vec![], pts));
    }
    let doc = Document::load_as(path, "observations file")?;
    // Its keys, types and missing entries are named as a study's are.
    let raw: RawObservations = doc.section("")?;
    let at = At { doc: &doc };
    Ok((
        regimes(&at, "", &raw.regime, per, way, max_period)?,
        points(&at, "", &raw.point, per, physical)?,
    ))
}
