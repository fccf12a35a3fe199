//! # `calibrate`: the unknown parameters fitted to observations
//!
//! Runs [`crate::calibrate`] on the study's `[calibrate]` section, its
//! every evaluation journalled (a killed run resumes to the same bits with
//! `--resume`), and writes the result set: `calibration.json` (the score
//! before and after, the fit per observation, the sensitivity of the score
//! to each unknown and the unknowns the observations cannot identify),
//! `history.csv` (every evaluation) and `calibrated.toml`, a study that
//! extends the input with the fitted values and runs as it is.

use super::optimise::with_search_journal;
use super::{missing, Kind};
use crate::app::cli::{
    key_overrides, kind_override, out_args, study_args, ArgSpec, Args, CommandSpec,
};
use crate::app::exec::{Analysis, Ctx, Runnable};
use crate::app::Error;
use crate::calibrate::{calibrate, CalibrateSpec, Calibration, Scored};
use crate::results::{write_json, write_text, OutputError};
use crate::study::{Document, Override, Study, StudyError};
use std::collections::BTreeMap;
use std::path::Path;

/// The kind.
pub static KIND: Kind = Kind {
    name: "calibrate",
    models: super::ALL_MODELS,
    uses_initial: false,
    study_kinds: &["calibrate"],
    section: Some("calibrate"),
    command,
    overrides,
    check: |s| CalibrateSpec::from_study(s).map(|_| ()),
    prepare,
    from_shard: super::no_shards,
    report: &[&crate::report::parts::CALIBRATE],
};

fn command() -> CommandSpec {
    let mut args = study_args();
    args.extend([
        ArgSpec::int(
            "budget",
            "Distinct evaluations of the fit (overrides calibrate.budget).",
        )
        .key("calibrate.budget"),
        ArgSpec::int("seed", "Seed of the search (overrides calibrate.seed).")
            .key("calibrate.seed"),
        ArgSpec::flag(
            "resume",
            "Take the evaluations an interrupted run has journalled (the search replays them).",
        ),
    ]);
    args.extend(out_args());
    CommandSpec {
        name: "calibrate",
        about: "Fit unknown study keys (bounds, priors) to observations: a regime table over speed, dynamic factors, RMS transmission errors and mesh-order amplitudes at steady speeds, a measured Campbell matrix.",
        args,
    }
}

fn overrides(args: &Args) -> Result<Vec<Override>, StudyError> {
    let mut o = vec![kind_override("calibrate")];
    o.extend(key_overrides(&command(), args));
    Ok(o)
}

fn prepare(study: Study, _: &Args) -> Result<Box<dyn Runnable>, Error> {
    let spec = CalibrateSpec::from_study(&study)?.ok_or_else(|| {
        missing(
            &study,
            "calibrate",
            "the unknowns with their bounds and the observations",
        )
    })?;
    Ok(Box::new(Calibrate { study, spec }))
}

/// A calibration run.
pub struct Calibrate {
    study: Study,
    spec: CalibrateSpec,
}

/// What a calibration wrote.
pub struct Calibrated {
    fit: Calibration,
    evaluations: usize,
}

impl Analysis for Calibrate {
    type Unit = ();
    type Output = Calibrated;

    fn kind(&self) -> &'static str {
        "calibrate"
    }
    fn study(&self) -> &Study {
        &self.study
    }
    fn unit_name(&self) -> &'static str {
        "evaluations"
    }
    fn fingerprint(&self) -> String {
        crate::results::shard::fingerprint(&self.study, &self.spec)
    }
    fn estimate(&self) -> crate::app::resources::Estimate {
        crate::app::resources::calibrate(&self.study.case, &self.spec)
    }
    fn memory_what(&self) -> &'static str {
        "calibration"
    }
    fn write(&self, _: Vec<()>, dir: &Path, ctx: &Ctx<'_>) -> Result<Calibrated, Error> {
        let fp = self.fingerprint();
        let p = ctx.progress;
        p.begin(self.spec.search.budget as u64, "evaluations");
        let (fit, from_journal, computed) = with_search_journal(ctx, &fp, |cp| {
            calibrate(&self.study.case, &self.spec, &|| p.tick(), cp).map_err(Error::from)
        })?;
        p.end();
        ctx.journalled(from_journal, computed);
        write_results(&self.study, &self.spec, &fit, dir)?;
        Ok(Calibrated {
            evaluations: fit.search.history.len(),
            fit,
        })
    }
    fn summary(&self, c: &Calibrated, dir: &Path, seconds: f64) -> String {
        summary(&self.study, &self.spec, c, dir, seconds)
    }
}

/// One unknown in `calibration.json`.
#[derive(serde::Serialize)]
struct UnknownRecord<'a> {
    key: &'a str,
    min: f64,
    max: f64,
    start: f64,
    prior: Option<(f64, f64)>,
    fitted: f64,
    identified: bool,
    at_minimum: bool,
    /// Whether the score rises on both sides (else, where it changes, the
    /// value is a plateau's edge: a bound).
    bounded: bool,
    score_change: f64,
    /// 95 % interval (with amplitude observations).
    interval_95: Option<[f64; 2]>,
    /// Whether that interval reaches a bound.
    reaches_bounds: Option<bool>,
}

/// `calibration.json`.
#[derive(serde::Serialize)]
struct Record<'a> {
    study: &'a str,
    file: &'a str,
    unknowns: Vec<UnknownRecord<'a>>,
    observations_file: Option<&'a str>,
    regimes: &'a [crate::calibrate::Regime],
    points: &'a [crate::calibrate::SteadyPoint],
    campbell: Option<&'a crate::calibrate::CampbellObs>,
    weights: crate::calibrate::Weights,
    score_before: f64,
    score_after: f64,
    before: &'a Scored,
    after: &'a Scored,
    sensitivity: &'a [crate::calibrate::Sensitivity],
    uncertainty: Option<&'a crate::calibrate::Uncertainty>,
    noise: crate::calibrate::Noise,
    identified_within: f64,
    evaluations: usize,
    cache_hits: usize,
    termination: &'a crate::optimise::search::Termination,
    calibrated_study: &'static str,
    parameters: crate::results::ParameterRecord,
}

/// The result files of a calibration into `dir`.
fn write_results(
    study: &Study,
    spec: &CalibrateSpec,
    fit: &Calibration,
    dir: &Path,
) -> Result<(), Error> {
    let unknowns = spec
        .unknowns
        .iter()
        .zip(&fit.sensitivity)
        .zip(&fit.after.values)
        .enumerate()
        .map(|(i, ((u, s), &v))| UnknownRecord {
            key: u.knob.name(),
            min: u.min,
            max: u.max,
            start: u.start,
            prior: u.prior,
            fitted: v,
            identified: s.identified,
            at_minimum: s.at_minimum,
            bounded: s.bounded,
            score_change: s.change,
            interval_95: fit.uncertainty.as_ref().map(|x| x.intervals[i].interval_95),
            reaches_bounds: fit
                .uncertainty
                .as_ref()
                .map(|x| x.intervals[i].reaches_bounds),
        })
        .collect();
    let record = Record {
        study: &study.name,
        file: &study.file,
        unknowns,
        observations_file: spec.observations_file.as_deref(),
        regimes: &spec.regimes,
        points: &spec.points,
        campbell: spec.campbell.as_ref(),
        weights: spec.weights,
        score_before: fit.before.score,
        score_after: fit.after.score,
        before: &fit.before,
        after: &fit.after,
        sensitivity: &fit.sensitivity,
        uncertainty: fit.uncertainty.as_ref(),
        noise: spec.noise,
        identified_within: spec.identified_within,
        evaluations: fit.search.history.len(),
        cache_hits: fit.search.cache_hits,
        termination: &fit.search.termination,
        calibrated_study: "calibrated.toml",
        parameters: crate::results::ParameterRecord::of(study),
    };
    write_json(dir, "calibration.json", &record)?;
    figures(spec, fit, dir)?;
    write_text(dir, "history.csv", &history_csv(spec, fit))?;
    let toml = calibrated_toml(study, spec, fit)?;
    let path = write_text(dir, "calibrated.toml", &toml)?;
    // The calibrated study must run as it is: load it back.
    // A failure here discards the staged folder, so the message itself
    // carries the fitted values (not a pointer to a file that is gone).
    let fitted = spec
        .unknowns
        .iter()
        .zip(&fit.after.values)
        .map(|(u, v)| format!("{} = {v}", u.knob.name()))
        .collect::<Vec<_>>()
        .join(", ");
    let doc = Document::load(&path).map_err(|e| {
        Error::Input(format!(
            "the calibrated study does not load ({e}); no results were kept; the fitted values: {fitted}"
        ))
    })?;
    Study::from_document(doc, &[]).map_err(|e| {
        Error::Input(format!(
            "the calibrated study does not validate ({e}); no results were kept; the fitted values: {fitted}"
        ))
    })?;
    Ok(())
}

/// The colour of a class (observed or the model's).
fn colour(class: &str) -> (u8, u8, u8) {
    match class {
        "period-1" => (46, 139, 87),
        "quasi-periodic" => (128, 90, 200),
        "chaotic" => (200, 40, 40),
        "not periodic" => (120, 30, 70),
        c if c.starts_with("period-") => (230, 160, 30),
        _ => (170, 170, 170),
    }
}

/// `calibration_regimes.svg/png`: per direction the observed table, the
/// model with the study's values and the calibrated model, sample by
/// sample; `calibration_points.svg/png`: observed amplitudes over Omega
/// with the model's before and after.
fn figures(spec: &CalibrateSpec, fit: &Calibration, dir: &Path) -> Result<(), Error> {
    use crate::plot::{write_bands, BandChart, BandRow, Figure, Mark, Panel, Series};
    let plot_err = |e: crate::plot::PlotError| {
        Error::Output(OutputError {
            path: dir.display().to_string(),
            message: e.to_string(),
        })
    };
    if !spec.regimes.is_empty() {
        let mut rows = vec![];
        for way in ["up", "down"] {
            let of = |s: &Scored| -> Vec<(f64, f64, (u8, u8, u8))> {
                s.regime_fit
                    .iter()
                    .filter(|r| r.direction == way)
                    .flat_map(|r| {
                        let w = (r.to_omega - r.from_omega) / r.model.len().max(1) as f64;
                        r.model.iter().enumerate().map(move |(j, c)| {
                            let a = r.from_omega + j as f64 * w;
                            (a, a + w, colour(c))
                        })
                    })
                    .collect()
            };
            let observed: Vec<(f64, f64, (u8, u8, u8))> = fit
                .after
                .regime_fit
                .iter()
                .filter(|r| r.direction == way)
                .map(|r| (r.from_omega, r.to_omega, colour(&r.observed)))
                .collect();
            if observed.is_empty() {
                continue;
            }
            rows.push(BandRow {
                label: format!("observed ({way})"),
                bands: observed,
            });
            rows.push(BandRow {
                label: format!("study's values ({way})"),
                bands: of(&fit.before),
            });
            rows.push(BandRow {
                label: format!("calibrated ({way})"),
                bands: of(&fit.after),
            });
        }
        let lo = spec
            .regimes
            .iter()
            .map(|r| r.from_omega)
            .fold(f64::INFINITY, f64::min);
        let hi = spec.regimes.iter().map(|r| r.to_omega).fold(0.0, f64::max);
        let legend = [
            "period-1",
            "period-2",
            "quasi-periodic",
            "chaotic",
            "not periodic",
            "unresolved",
        ]
        .iter()
        .map(|c| {
            let name = match *c {
                "period-2" => "period n >= 2",
                "not periodic" => "not periodic (observed)",
                "unresolved" => "unresolved / failed",
                c => c,
            };
            (name.to_string(), colour(c))
        })
        .collect();
        let chart = BandChart {
            title: format!(
                "Regime table: observed and model (disagreement {:.3} before, {:.3} after)",
                fit.before.regimes.unwrap_or(0.0),
                fit.after.regimes.unwrap_or(0.0)
            ),
            x_label: "Omega = w_mesh / w_n".into(),
            x_range: (lo, hi),
            rows,
            legend,
            ..BandChart::default()
        };
        let height = 150 + 56 * chart.rows.len() as u32;
        write_bands(&dir.join("calibration_regimes"), &chart, (1100, height)).map_err(plot_err)?;
    }
    type Pick = fn(&crate::calibrate::PointFit) -> Option<crate::calibrate::Residual>;
    let quantities: [(&str, Pick); 9] = [
        ("dynamic factor", |p| p.dynamic_factor),
        ("RMS transmission error (um)", |p| p.rms_dte_um),
        ("RMS transmission error (units of b)", |p| p.rms_dte),
        ("mesh order 1 amplitude (um)", |p| p.orders_um[0]),
        ("mesh order 2 amplitude (um)", |p| p.orders_um[1]),
        ("mesh order 3 amplitude (um)", |p| p.orders_um[2]),
        ("mesh order 1 amplitude (units of b)", |p| p.orders[0]),
        ("mesh order 2 amplitude (units of b)", |p| p.orders[1]),
        ("mesh order 3 amplitude (units of b)", |p| p.orders[2]),
    ];
    let mut panels = vec![];
    for (label, pick) in quantities {
        let series = |s: &Scored, f: fn(&crate::calibrate::Residual) -> f64| -> Vec<(f64, f64)> {
            let mut v: Vec<(f64, f64)> = s
                .point_fit
                .iter()
                .filter_map(|p| pick(p).map(|r| (p.omega, f(&r))))
                .collect();
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            v
        };
        let observed = series(&fit.after, |r| r.observed);
        if observed.is_empty() {
            continue;
        }
        panels.push(Panel {
            x_label: "Omega = w_mesh / w_n".into(),
            y_label: label.into(),
            series: vec![
                Series {
                    label: "observed".into(),
                    points: observed,
                    color: (0, 0, 0),
                    mark: Mark::Dots(4),
                },
                Series {
                    label: "study's values".into(),
                    points: series(&fit.before, |r| r.model),
                    color: (150, 150, 150),
                    mark: Mark::Dashed(2),
                },
                Series {
                    label: "calibrated".into(),
                    points: series(&fit.after, |r| r.model),
                    color: (31, 119, 180),
                    mark: Mark::Line(2),
                },
            ],
            weight: 1.0,
            ..Panel::default()
        });
    }
    if !panels.is_empty() {
        let n = panels.len() as u32;
        let fig = Figure {
            title: format!(
                "Steady points: observed and model (mean squared log ratio {:.3e} before, {:.3e} after)",
                fit.before.points.unwrap_or(0.0),
                fit.after.points.unwrap_or(0.0)
            ),
            panels,
            size: (1000, 120 + 300 * n),
        };
        crate::results::write_fig(dir, "calibration_points", &fig)?;
    }
    if let Some(obs) = &spec.campbell {
        crate::results::write_fig(dir, "calibration_campbell", &campbell_figure(obs, fit))?;
    }
    Ok(())
}

/// `calibration_campbell.svg/png`: per mesh order the measured track over
/// rpm with the model's before and after, dB re 1 um.
fn campbell_figure(obs: &crate::calibrate::CampbellObs, fit: &Calibration) -> crate::plot::Figure {
    use crate::plot::{Figure, Mark, Panel, Series};
    let db = |a: f64| 20.0 * a.max(obs.floor_um).max(1e-9).log10();
    let mut panels = vec![];
    for order in 1..=crate::analysis::MESH_ORDERS {
        let track = |s: &Scored, model: bool| -> Vec<(f64, f64)> {
            s.track_fit
                .iter()
                .filter(|t| t.order == order)
                .map(|t| {
                    let a = if model {
                        t.amplitude_um.model
                    } else {
                        t.amplitude_um.observed
                    };
                    (t.rpm, db(a))
                })
                .collect()
        };
        let observed = track(&fit.after, false);
        if observed.is_empty() {
            continue;
        }
        panels.push(Panel {
            x_label: "pinion speed, rpm".into(),
            y_label: format!("order {order}, dB re 1 um"),
            series: vec![
                Series {
                    label: "measured".into(),
                    points: observed,
                    color: (0, 0, 0),
                    mark: Mark::Dots(4),
                },
                Series {
                    label: "study's values".into(),
                    points: track(&fit.before, true),
                    color: (150, 150, 150),
                    mark: Mark::Dashed(2),
                },
                Series {
                    label: "calibrated".into(),
                    points: track(&fit.after, true),
                    color: (31, 119, 180),
                    mark: Mark::Line(2),
                },
            ],
            weight: 1.0,
            ..Panel::default()
        });
    }
    let n = panels.len() as u32;
    Figure {
        title: format!(
            "Campbell tracks ({}): measured and model (mean squared log ratio {:.3e} before, {:.3e} after)",
            obs.file,
            fit.before.campbell.unwrap_or(0.0),
            fit.after.campbell.unwrap_or(0.0)
        ),
        panels,
        size: (1000, 120 + 280 * n.max(1)),
    }
}

/// `history.csv`: every evaluation in the search's order.
fn history_csv(spec: &CalibrateSpec, fit: &Calibration) -> String {
    let mut s = String::from("evaluation,phase,score");
    for u in &spec.unknowns {
        s.push(',');
        s.push_str(u.knob.name());
    }
    s.push_str(",regimes,points,campbell,prior,failure\n");
    let opt = |v: Option<f64>| v.map(|x| format!("{x:.9e}")).unwrap_or_default();
    for (i, e) in fit.search.history.iter().enumerate() {
        let d = &e.detail;
        s.push_str(&format!("{i},{},{:.9e}", e.phase.name(), d.score));
        for v in &d.values {
            s.push_str(&format!(",{v:.9e}"));
        }
        let failure = d
            .failure
            .as_deref()
            .map(|f| format!("\"{}\"", f.replace('"', "'")))
            .unwrap_or_default();
        s.push_str(&format!(
            ",{},{},{},{:.9e},{failure}\n",
            opt(d.regimes),
            opt(d.points),
            opt(d.campbell),
            d.prior
        ));
    }
    s
}

/// `calibrated.toml`: extends the input study (its absolute path) with
/// the run's overrides and the fitted values, as a `simulate` study.
fn calibrated_toml(
    study: &Study,
    spec: &CalibrateSpec,
    fit: &Calibration,
) -> Result<String, Error> {
    let after = &fit.after;
    let base = std::fs::canonicalize(&study.file).map_err(|e| {
        Error::Output(OutputError {
            path: study.file.clone(),
            message: format!("cannot resolve the study file's path: {e}"),
        })
    })?;
    let mut keys: BTreeMap<String, toml::Value> = BTreeMap::new();
    for o in &study.overrides {
        if let Ok(o) = Override::parse(o) {
            // The header below writes extends, name and description; an
            // override of these names the run, not the calibrated study,
            // and written twice it would not load.
            let header = matches!(o.key.as_str(), "extends" | "name" | "description");
            if !(header || o.key.starts_with("analysis.") || o.key.starts_with("calibrate.")) {
                keys.insert(o.key.clone(), o.value.clone());
            }
        }
    }
    for (u, &v) in spec.unknowns.iter().zip(&after.values) {
        keys.insert(u.knob.name().to_string(), toml::Value::Float(v));
    }
    let quote = |s: &str| toml::Value::String(s.to_string()).to_string();
    let mut t = format!(
        "# Written by `gearchaos calibrate` from {}: the study with its unknowns at\n# their fitted values (score {:.6} before, {:.6} after; see calibration.json).\nextends = {}\nname = {}\ndescription = {}\n",
        study.file.replace('\n', " "),
        fit.before.score,
        after.score,
        quote(&base.display().to_string()),
        quote(&format!("{}-calibrated", study.name)),
        quote(&format!("{}, calibrated", study.name)),
    );
    for (k, v) in &keys {
        t.push_str(&format!("{k} = {v}\n"));
    }
    t.push_str("\n[analysis]\nkind = \"simulate\"\n");
    Ok(t)
}

/// The console paragraph.
fn summary(
    study: &Study,
    spec: &CalibrateSpec,
    c: &Calibrated,
    dir: &Path,
    seconds: f64,
) -> String {
    let f = &c.fit;
    let part = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.4}"));
    let mut s = format!(
        "{}: calibration of {} unknown(s) to {} regime interval(s), {} steady point(s) and {} Campbell track point(s)\n  score {:.5} before -> {:.5} after (regime disagreement {} -> {}, points' mean squared log ratio {} -> {}, Campbell tracks' {} -> {})\n",
        study.name,
        spec.unknowns.len(),
        spec.regimes.len(),
        spec.points.len(),
        spec.campbell.as_ref().map_or(0, |c| c.observations()),
        f.before.score,
        f.after.score,
        part(f.before.regimes),
        part(f.after.regimes),
        part(f.before.points),
        part(f.after.points),
        part(f.before.campbell),
        part(f.after.campbell),
    );
    for (i, ((u, sens), v)) in spec
        .unknowns
        .iter()
        .zip(&f.sensitivity)
        .zip(&f.after.values)
        .enumerate()
    {
        let interval = f.uncertainty.as_ref().map(|x| &x.intervals[i]);
        let verdict = if let (true, Some(iv)) = (sens.identified, interval) {
            format!(
                "identified: 95 % interval {:.6} .. {:.6} (sd {:.3e})",
                iv.interval_95[0], iv.interval_95[1], iv.sd
            )
        } else if sens.identified {
            format!("identified (score change {:.3e} at ±10 %)", sens.change)
        } else if !sens.at_minimum {
            let lowest = sens.steps.iter().map(|s| s.1).fold(f64::INFINITY, f64::min);
            format!(
                "NOT identified: not at a minimum (a ±10 % step lowers the score to {lowest:.3e}: the search stopped short; raise calibrate.budget)"
            )
        } else if let Some(iv) = interval {
            format!(
                "NOT identified: 95 % interval {:.6} .. {:.6}{} (wider than {} of the value allowed)",
                iv.interval_95[0],
                iv.interval_95[1],
                if iv.reaches_bounds { ", reaching its bounds" } else { "" },
                spec.identified_within
            )
        } else if sens.change > crate::calibrate::flatness(f.after.score) {
            let side = sens
                .steps
                .iter()
                .find(|(_, sc)| *sc > f.after.score + crate::calibrate::flatness(f.after.score))
                .map_or("one side", |(y, _)| if *y < *v { "below" } else { "above" });
            format!(
                "NOT identified: the score rises only {side} it (the edge of a plateau of equal scores: a bound, not a value)"
            )
        } else {
            "NOT identified: the score is flat in it (its value is not a recovery)".to_string()
        };
        s.push_str(&format!(
            "  {:<32} {:>12.6} -> {:>12.6}  {verdict}\n",
            u.knob.name(),
            u.start,
            v
        ));
    }
    for r in &f.after.regime_fit {
        s.push_str(&format!(
            "  Omega {:.4} .. {:.4} ({}): observed {}, model {} ({:.0} % agree)\n",
            r.from_omega,
            r.to_omega,
            r.direction,
            r.observed,
            r.model.join(" "),
            100.0 * r.agreement
        ));
    }
    if let Some(e) = &f.after.failure {
        s.push_str(&format!("  the best values' simulation failed: {e}\n"));
    }
    s.push_str(&format!(
        "  {} evaluations in {seconds:.1} s; calibrated study {}; results in {}\n",
        c.evaluations,
        dir.join("calibrated.toml").display(),
        dir.display()
    ));
    s
}
