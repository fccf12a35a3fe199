//! The evidence sections of the report: the gear pair, motion regimes,
//! stability maps, design windows, representative motions, reproduction.

use super::findings::{map_shares, run_name};
use super::format::{opt, rpm, sig, signed, thousands};
use super::render::{Block, Section, TableRow};
use super::{Content, ResultSet};
use crate::analysis::{analyse, InitialState, PointResult};
use crate::optimise::spec::defaults::VERIFY_KICK;
use crate::optimise::{OptimiseSpec, VerifiedInterval};
use crate::results::point::write_point;
use crate::results::sweep::PointRow;
use crate::results::ParameterRecord;
use crate::study::{Knob, Study};
use crate::sweep::{continuation_start, Direction, Start};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;

/// The gear pair: physical parameters (given / assumed) and groups.
pub(super) fn gear(sets: &[ResultSet]) -> Section {
    let p = sets[0].parameters();
    let assumed: BTreeMap<&str, &str> = p
        .assumed
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    let flag = |keys: &[&str]| {
        if keys.iter().any(|k| assumed.contains_key(*k)) {
            "assumed".to_string()
        } else {
            "given".to_string()
        }
    };
    let mut rows = vec![];
    if let Some(ph) = &p.physical {
        // Quantities a [gear] drawing gave (unless the study overrides them).
        let drawn = |name: &str| -> bool {
            let Some(g) = &p.gear else { return false };
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-300);
            match name {
                "teeth z1 / z2"
                | "mesh radius R1 / R2"
                | "normal module"
                | "pressure / helix angle"
                | "face width" => true,
                "mass m1 / m2" | "inertia J1 / J2" => !g.masses_given,
                "mean mesh stiffness k_m" => close(ph.mesh_stiffness_n_m, g.iso_mesh_stiffness_n_m),
                "stiffness harmonics a_n/k_m, b_n/k_m" => {
                    ph.stiffness_cos == g.harmonics_cos && ph.stiffness_sin == g.harmonics_sin
                }
                "backlash b / 2b" => close(2e6 * ph.half_backlash_m, g.backlash.used_um),
                _ => false,
            }
        };
        let mut row = |name: &str, value: String, keys: &[&str]| {
            let source = match flag(keys) {
                f if f == "given" && drawn(name) => "from the drawing".to_string(),
                f => f,
            };
            rows.push((vec![name.to_string(), value, source], vec![]));
        };
        row(
            "teeth z1 / z2",
            format!("{} / {}", ph.teeth[0], ph.teeth[1]),
            &[],
        );
        row(
            "mesh radius R1 / R2",
            format!(
                "{:.3} / {:.3} mm",
                1e3 * ph.mesh_radius_m[0],
                1e3 * ph.mesh_radius_m[1]
            ),
            &[],
        );
        row(
            "normal module",
            format!("{:.2} mm", 1e3 * ph.normal_module_m),
            &[],
        );
        row(
            "pressure / helix angle",
            format!(
                "{:.1} / {:.1} deg",
                ph.pressure_angle_rad.to_degrees(),
                ph.helix_angle_rad.to_degrees()
            ),
            &[],
        );
        row(
            "face width",
            format!("{:.1} mm", 1e3 * ph.face_width_m),
            &[],
        );
        row(
            "density",
            format!("{:.0} kg/m³", ph.density_kg_m3),
            &["geometry.density_kg_m3"],
        );
        row(
            "mass m1 / m2",
            format!("{:.3} / {:.2} kg", ph.mass_kg[0], ph.mass_kg[1]),
            &["geometry.mass_pinion_kg", "geometry.mass_gear_kg"],
        );
        row(
            "inertia J1 / J2",
            format!(
                "{:.4} / {:.3} kg m²",
                ph.inertia_kg_m2[0], ph.inertia_kg_m2[1]
            ),
            &[
                "geometry.inertia_pinion_kg_m2",
                "geometry.inertia_gear_kg_m2",
            ],
        );
        row(
            "mean mesh stiffness k_m",
            format!("{:.4e} N/m", ph.mesh_stiffness_n_m),
            &[],
        );
        row(
            "stiffness harmonics a_n/k_m, b_n/k_m",
            format!("{:?} / {:?}", ph.stiffness_cos, ph.stiffness_sin),
            &["mesh.stiffness_cos", "mesh.stiffness_sin"],
        );
        let b = ph.half_backlash_m;
        row(
            "backlash b / 2b",
            format!("{:.1} / {:.1} µm", 1e6 * b, 2e6 * b),
            &[],
        );
        row(
            "mesh damping ratio ζ_m",
            format!("{:.3}", ph.mesh_damping_ratio),
            &["mesh.damping_ratio"],
        );
        row(
            "transmission error e0 / ea / phase",
            format!(
                "{:.1} / {:.1} µm / {:.0} deg",
                1e6 * ph.te_mean_m,
                1e6 * ph.te_amplitude_m,
                ph.te_phase_rad.to_degrees()
            ),
            &[
                "transmission_error.mean_um",
                "transmission_error.amplitude_um",
                "transmission_error.phase_deg",
            ],
        );
        let k = &ph.bearing_stiffness_n_m;
        row(
            "bearing stiffness (pinion y, z; gear y, z)",
            format!(
                "{:.3e}, {:.3e}; {:.3e}, {:.3e} N/m",
                k[0][0], k[0][1], k[1][0], k[1][1]
            ),
            &["bearings.stiffness_n_per_m"],
        );
        row(
            "bearing damping ratio",
            format!("{:?}", ph.bearing_damping_ratio),
            &["bearings.damping_ratio"],
        );
        let ft = ph.tangential_force_n;
        row(
            "tangential load F_T / pinion torque",
            format!(
                "{} N / {} N m",
                thousands(ft),
                thousands(ft * ph.mesh_radius_m[0])
            ),
            &["load.pinion_torque_nm", "load.tangential_force_n"],
        );
    }
    let g = &p.dimensionless;
    let mut drows = vec![];
    let mut d = |name: &str, value: String| drows.push((vec![name.to_string(), value], vec![]));
    d(
        "cc, cs (direction cosines)",
        format!("{}, {}", sig(g.cc, 5), sig(g.cs, 5)),
    );
    d(
        "μ1, μ2 = m_e / m_i",
        format!("{}, {}", sig(g.mu[0], 5), sig(g.mu[1], 5)),
    );
    d(
        "r_1y, r_1z, r_2y, r_2z",
        g.r.iter()
            .map(|x| sig(*x, 5))
            .collect::<Vec<_>>()
            .join(", "),
    );
    d("ζ_m", sig(g.zeta_m, 3));
    d("F_m = F_T / (k_m b)", sig(g.f_m, 5));
    d(
        "E_0, E_a = e / b",
        format!("{}, {}", sig(g.e_0, 4), sig(g.e_a, 5)),
    );
    if let Some(sc) = &g.scale {
        let wn = sc.natural_frequency_rad_s;
        d(
            "natural frequency w_n",
            format!(
                "{} rad/s ({} Hz)",
                thousands(wn),
                thousands(wn / std::f64::consts::TAU)
            ),
        );
        d(
            "equivalent mass m_e",
            format!("{:.4} kg", sc.equivalent_mass_kg),
        );
        d(
            "pinion rpm per unit Omega",
            format!("{:.1} rpm", sc.rpm_per_omega()),
        );
    }
    let mut blocks = vec![Block::Para(format!(
        "Study file {}. The seed's 6-DOF bending–torsion–axial lumped model (5 DOF after removing the rigid-body rotation). Values marked “assumed” were not given by the seed study and are defaults or declared assumptions.",
        p.study_file
    ))];
    if !rows.is_empty() {
        blocks.push(Block::Table {
            header: vec!["physical parameter".into(), "value".into(), "source".into()],
            rows,
            row_class: "param".into(),
        });
    }
    blocks.push(Block::Table {
        header: vec!["dimensionless group".into(), "value".into()],
        rows: drows,
        row_class: "group".into(),
    });
    if !assumed.is_empty() {
        blocks.push(Block::Bullets(
            assumed
                .iter()
                .map(|(k, v)| format!("assumed: {k} = {v}"))
                .collect(),
        ));
    }
    blocks.extend(drawing_blocks(sets));
    if let Some(b) = comparison(sets) {
        blocks.extend(b);
    }
    Section {
        id: "gear-pair".into(),
        title: "The gear pair".into(),
        blocks,
    }
}

/// One parameter record per distinct gear pair (the same physical
/// parameters and drawing), named after its studies, in the order they
/// first appear.
fn studies(sets: &[ResultSet]) -> Vec<(String, &ParameterRecord)> {
    let mut out: Vec<(Vec<&str>, &ParameterRecord)> = vec![];
    for s in sets {
        let p = s.parameters();
        let same = |q: &ParameterRecord| {
            q.physical == p.physical && q.gear == p.gear && q.dimensionless == p.dimensionless
        };
        match out.iter_mut().find(|(_, q)| same(q)) {
            Some((names, _)) if !names.contains(&s.study()) => names.push(s.study()),
            Some(_) => {}
            None => out.push((vec![s.study()], p)),
        }
    }
    out.into_iter().map(|(n, p)| (n.join(", "), p)).collect()
}

/// Five significant digits, exponent form for large values.
fn value5(x: f64) -> String {
    if x.abs() >= 1e5 {
        format!("{x:.4e}")
    } else {
        sig(x, 5)
    }
}

/// What each study's `[gear]` drawing gave: the ISO 21771 geometry, ISO
/// 6336-1 method B stiffness and K_v, tolerances and backlash, beside the
/// model's values.
fn drawing_blocks(sets: &[ResultSet]) -> Vec<Block> {
    let mut blocks = vec![];
    for (name, p) in studies(sets) {
        let Some(g) = &p.gear else { continue };
        // K_v at the operating point of a single-point study.
        let speed = sets.iter().find_map(|s| match &s.content {
            Content::Point(pt) if name.split(", ").any(|n| n == s.study()) => pt.rpm,
            _ => None,
        });
        let mut rows: Vec<TableRow> = g
            .rows(speed)
            .into_iter()
            .map(|(k, v)| (vec![k, v], vec![]))
            .collect();
        if let Some(ph) = &p.physical {
            let k = ph.mesh_stiffness_n_m;
            rows.push((
                vec![
                    "model mean mesh stiffness k_m (to ISO c_γα b)".into(),
                    format!(
                        "{k:.4e} N/m ({:.3} × the ISO value{})",
                        k / g.iso_mesh_stiffness_n_m,
                        if (k / g.iso_mesh_stiffness_n_m - 1.0).abs() < 1e-9 {
                            ", the ISO value is used"
                        } else {
                            ": stated in the study, overriding ISO"
                        }
                    ),
                ],
                vec![],
            ));
        }
        blocks.push(Block::Para(format!(
            "From the gear drawing of {name} (ISO 21771 geometry, ISO 6336-1 method B stiffness and dynamic factor, ISO 1328-1:1995 tolerances, ISO/TR 10064-2 backlash guidance). The transmission-error amplitude from the accuracy grade is an estimate."
        )));
        blocks.push(Block::Table {
            header: vec!["derived quantity".into(), "value".into()],
            rows,
            row_class: "param".into(),
        });
        let mut notes: Vec<String> =
            g.kv.iter()
                .flat_map(|k| k.caveats.iter().map(|c| format!("ISO K_v caveat: {c}.")))
                .collect();
        notes.extend(g.notes.iter().map(|n| format!("Note: {n}.")));
        notes.push(format!("Lever arm: {}", g.lever_arm_note));
        blocks.push(Block::Bullets(notes));
    }
    blocks
}

/// The studies' model inputs side by side (with the ratio of two), when the
/// report holds more than one study of a pair: e.g. the seed stated against
/// the seed derived from its drawing.
fn comparison(sets: &[ResultSet]) -> Option<Vec<Block>> {
    let all = studies(sets);
    let mut list: Vec<(&str, &crate::model::Physical, &ParameterRecord)> = all
        .iter()
        .filter_map(|(n, p)| p.physical.as_ref().map(|ph| (n.as_str(), ph, *p)))
        .collect();
    // Stated pairs first, so a ratio reads "drawing / stated".
    list.sort_by_key(|(_, _, p)| p.gear.is_some());
    if list.len() < 2 || !list.iter().any(|(_, _, p)| p.gear.is_some()) {
        return None;
    }
    type Pick = fn(&crate::model::Physical, &ParameterRecord) -> Option<f64>;
    let quantities: [(&str, Pick); 12] = [
        ("mean mesh stiffness k_m, N/m", |ph, _| {
            Some(ph.mesh_stiffness_n_m)
        }),
        ("first stiffness harmonic |a_1, b_1| / k_m", |ph, _| {
            Some(ph.stiffness_cos.first()?.hypot(*ph.stiffness_sin.first()?))
        }),
        ("mesh radius R1, mm", |ph, _| {
            Some(1e3 * ph.mesh_radius_m[0])
        }),
        ("mesh radius R2, mm", |ph, _| {
            Some(1e3 * ph.mesh_radius_m[1])
        }),
        ("mass m1, kg", |ph, _| Some(ph.mass_kg[0])),
        ("mass m2, kg", |ph, _| Some(ph.mass_kg[1])),
        ("inertia J1, kg m²", |ph, _| Some(ph.inertia_kg_m2[0])),
        ("inertia J2, kg m²", |ph, _| Some(ph.inertia_kg_m2[1])),
        ("total backlash 2b, µm", |ph, _| {
            Some(2e6 * ph.half_backlash_m)
        }),
        ("TE amplitude e_a, µm", |ph, _| {
            Some(1e6 * ph.te_amplitude_m)
        }),
        ("natural frequency w_n, rad/s", |_, p| {
            p.dimensionless
                .scale
                .as_ref()
                .map(|s| s.natural_frequency_rad_s)
        }),
        ("load F_m = F_T / (k_m b)", |_, p| Some(p.dimensionless.f_m)),
    ];
    let two = list.len() == 2;
    let mut header = vec!["model input".to_string()];
    header.extend(list.iter().map(|(n, _, _)| n.to_string()));
    if two {
        header.push("ratio (right / left)".into());
    }
    let rows: Vec<TableRow> = quantities
        .iter()
        .map(|(name, pick)| {
            let vals: Vec<Option<f64>> = list.iter().map(|(_, ph, p)| pick(ph, p)).collect();
            let mut cells = vec![name.to_string()];
            cells.extend(vals.iter().map(|v| opt(*v, value5)));
            if two {
                cells.push(match (vals[0], vals[1]) {
                    (Some(a), Some(b)) if a != 0.0 => format!("{:.3}", b / a),
                    _ => "–".into(),
                });
            }
            (cells, vec![])
        })
        .collect();
    Some(vec![
        Block::Para(
            "The studies' model inputs side by side: what the drawing derives against what a study states."
                .into(),
        ),
        Block::Table {
            header,
            rows,
            row_class: "param".into(),
        },
    ])
}

/// Regime tables and bifurcation diagrams of every sweep.
pub(super) fn regimes(sets: &[ResultSet]) -> Option<Section> {
    let sweeps: Vec<&ResultSet> = sets.iter().filter(|s| s.sweep().is_some()).collect();
    if sweeps.is_empty() {
        return None;
    }
    let mut blocks = vec![];
    for set in sweeps {
        let Some((sum, _)) = set.sweep() else {
            continue;
        };
        let speed = set.is_speed_sweep();
        let label = &sum.parameter_label;
        let mut header = vec!["direction".to_string()];
        if speed {
            header.extend(["Omega".into(), "speed (rpm)".into()]);
        } else {
            header.push(label.to_string());
        }
        header.extend([
            "class".into(),
            "points".into(),
            "LLE per tau".into(),
            "max dynamic factor".into(),
        ]);
        let rows = sum
            .regime_intervals
            .iter()
            .map(|v| {
                let mut cells = vec![run_name(v.direction).to_string()];
                if speed {
                    cells.push(format!(
                        "{:.3}–{:.3}",
                        v.from_omega.unwrap_or(f64::NAN),
                        v.to_omega.unwrap_or(f64::NAN)
                    ));
                    cells.push(format!(
                        "{}–{}",
                        rpm(v.from_rpm.unwrap_or(f64::NAN)),
                        rpm(v.to_rpm.unwrap_or(f64::NAN))
                    ));
                } else {
                    cells.push(format!("{}–{}", sig(v.from, 4), sig(v.to, 4)));
                }
                cells.push(v.class.to_string());
                cells.push(v.points.to_string());
                cells.push(match (v.lle_min, v.lle_max) {
                    (Some(lo), Some(hi)) => format!("{} … {}", signed(lo, 2), signed(hi, 2)),
                    _ => "–".into(),
                });
                cells.push(opt(v.max_dynamic_factor, |d| format!("{d:.2}")));
                let attrs = vec![
                    ("data-from".to_string(), format!("{:e}", v.from)),
                    ("data-to".to_string(), format!("{:e}", v.to)),
                    ("data-class".to_string(), v.class.to_string()),
                    ("data-direction".to_string(), v.direction.name().to_string()),
                ];
                (cells, attrs)
            })
            .collect();
        let start = match sum.sweep.start {
            Start::Continue => "continue",
            Start::Fresh => "fresh",
        };
        blocks.push(Block::Para(format!(
            "{} — sweep of {} ({} points per direction, {}); classes from the Poincaré points backed by the LLE.",
            set.rel, label, sum.sweep.axis.points, start
        )));
        blocks.push(Block::Table {
            header,
            rows,
            row_class: "regime".into(),
        });
        let fig = set.dir.join("bifurcation.svg");
        if fig.is_file() {
            blocks.push(Block::Figure {
                svg: fig,
                caption: format!(
                    "Bifurcation diagram of the dynamic transmission error X (Poincaré section once per mesh period) over {label}, with the largest Lyapunov exponent beneath."
                ),
            });
        }
    }
    Some(Section {
        id: "regimes".into(),
        title: "Motion regimes and bifurcation diagrams".into(),
        blocks,
    })
}

/// The stability maps.
pub(super) fn maps(sets: &[ResultSet]) -> Option<Section> {
    let maps: Vec<&ResultSet> = sets
        .iter()
        .filter(|s| matches!(s.content, Content::Map { .. }))
        .collect();
    if maps.is_empty() {
        return None;
    }
    let mut blocks = vec![];
    // Slices of 3-D maps: one paragraph with every slice's periodic share
    // and the figure grids of the slices, per 3-D map.
    let mut done3d: Vec<std::path::PathBuf> = vec![];
    for set in &maps {
        let Some(parent) = set.dir.parent() else {
            continue;
        };
        let Ok(m3) = crate::results::read_json::<crate::results::sweep::Map3dSummary>(
            &parent.join("map3d.json"),
        ) else {
            continue;
        };
        if done3d.iter().any(|d| d == parent) {
            continue;
        }
        done3d.push(parent.to_path_buf());
        let z = m3
            .map
            .z
            .as_ref()
            .map(|z| z.param.label())
            .unwrap_or_default();
        let shares: Vec<String> = m3
            .slices
            .iter()
            .map(|sl| {
                format!(
                    "{} = {}: {:.0} %",
                    z,
                    sig(sl.z, 4),
                    100.0 * sl.periodic_fraction
                )
            })
            .collect();
        blocks.push(Block::Para(format!(
            "3-D map {} ({} x {} x {} cells): periodic share per slice — {}.",
            m3.study,
            m3.map.x.points,
            m3.map.y.points,
            m3.slices.len(),
            shares.join("; ")
        )));
        let grids: Vec<Block> = [
            ("map3d_class.svg", "motion class"),
            (
                "map3d_lle.svg",
                "largest Lyapunov exponent, one colour scale over the slices",
            ),
            (
                "map3d_dynamic_factor.svg",
                "dynamic factor, one colour scale over the slices",
            ),
        ]
        .into_iter()
        .map(|(f, c)| (parent.join(f), c))
        .filter(|(p, _)| p.is_file())
        .map(|(svg, c)| Block::Figure {
            svg,
            caption: format!("3-D map {}, one panel per {z} slice: {c}.", m3.study),
        })
        .collect();
        if grids.is_empty() {
            // Results written before the figure grids: the slices' own maps.
            let figs: Vec<(std::path::PathBuf, String)> = m3
                .slices
                .iter()
                .map(|sl| {
                    (
                        parent.join(&sl.folder).join("map_class.svg"),
                        format!("{z} = {}", sig(sl.z, 4)),
                    )
                })
                .filter(|(p, _)| p.is_file())
                .collect();
            if !figs.is_empty() {
                blocks.push(Block::Row(figs));
            }
        }
        blocks.extend(grids);
    }
    for set in maps {
        let Content::Map { summary, .. } = &set.content else {
            continue;
        };
        if set
            .dir
            .parent()
            .is_some_and(|p| done3d.iter().any(|d| d == p))
        {
            continue;
        }
        let (periodic, _, _, total) = map_shares(&summary.class_counts);
        blocks.push(Block::Para(format!(
            "{}: {:.0} % of the {} cells periodic.",
            set.rel,
            100.0 * periodic / total.max(1.0),
            total
        )));
        for (f, c) in [
            ("map_class.svg", "motion class"),
            ("map_lle.svg", "largest Lyapunov exponent"),
            ("map_dynamic_factor.svg", "dynamic factor"),
        ] {
            let svg = set.dir.join(f);
            if svg.is_file() {
                blocks.push(Block::Figure {
                    svg,
                    caption: format!("Stability map: {c}."),
                });
            }
        }
    }
    Some(Section {
        id: "maps".into(),
        title: "Stability maps".into(),
        blocks,
    })
}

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
/// The robust design studies: the recommended band, its scores, its
/// re-verification and margins, the nominal design, the Pareto set.
/// Certifications: the verdict, the counts, the stable window, the first
/// failure, and the per-speed figure.
pub(super) fn certify(sets: &[ResultSet]) -> Option<Section> {
    let mut blocks = vec![];
    for set in sets {
        let Content::Certify(r) = &set.content else {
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

pub(super) fn robust(sets: &[ResultSet]) -> Option<Section> {
    use crate::results::robust::design_text;
    let studies: Vec<(&ResultSet, &crate::results::robust::RobustReport)> = sets
        .iter()
        .filter_map(|s| match &s.content {
            Content::Robust(r) => Some((s, r.as_ref())),
            _ => None,
        })
        .collect();
    if studies.is_empty() {
        return None;
    }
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
        let mut rows: Vec<TableRow> = vec![
            row("recommended", design_text(vars, &b.design)),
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
                    "{} distinct designs ({} from cache), {} point analyses",
                    r.evaluations, r.cache_hits, r.analyses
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
        blocks.push(Block::Para(format!("{}: {}", r.study, r.answer)));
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
        if fig.is_file() {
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

pub(super) fn design(sets: &[ResultSet]) -> Option<Section> {
    let (set, b, w) = sets.iter().find_map(|s| match &s.content {
        Content::Optimise { best, windows } => Some((s, best, windows)),
        _ => None,
    })?;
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
        Block::Para("Recommended design (best of the search), its scores over its speed window and its re-verification:".into()),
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
    for (file, caption) in [
        (
            "designs_map.svg",
            "Evaluated designs over the coarse stability map at the best speed window.",
        ),
        (
            "convergence.svg",
            "Objective of every evaluated design and the best so far.",
        ),
    ] {
        let p = set.dir.join(file);
        if p.is_file() {
            blocks.push(Block::Figure {
                svg: p,
                caption: caption.into(),
            });
        }
    }
    Some(Section {
        id: "design".into(),
        title: "Design windows and recommended design".into(),
        blocks,
    })
}

/// Representative points: `(class label, value in the swept unit, direction)`:
/// the middle of the longest run of each class (at most 8 classes).
fn representative_points(set: &ResultSet) -> Vec<(String, f64, Direction)> {
    let Some((_, rows)) = set.sweep() else {
        return vec![];
    };
    let mut best: BTreeMap<String, (usize, f64, Direction)> = BTreeMap::new();
    let mut i = 0;
    while i < rows.len() {
        let mut j = i;
        while j + 1 < rows.len()
            && rows[j + 1].point.class == rows[i].point.class
            && rows[j + 1].direction == rows[i].direction
        {
            j += 1;
        }
        let class = rows[i].point.class.to_string();
        let len = j - i + 1;
        let mid = rows[(i + j) / 2].value;
        if class != "failed" && best.get(&class).is_none_or(|b| len > b.0) {
            best.insert(class.clone(), (len, mid, rows[i].direction));
        }
        i = j + 1;
    }
    let mut v: Vec<(String, f64, Direction, usize)> = best
        .into_iter()
        .map(|(c, (n, x, d))| (c, x, d, n))
        .collect();
    v.sort_by_key(|x| std::cmp::Reverse(x.3));
    v.truncate(8);
    v.into_iter().map(|(c, x, d, _)| (c, x, d)).collect()
}

/// The values of one direction of a sweep, in run order, up to `value`.
fn path_to(rows: &[PointRow], direction: Direction, value: f64) -> Vec<f64> {
    let mut out = vec![];
    for r in rows.iter().filter(|r| r.direction == direction) {
        out.push(r.value);
        if (r.value - value).abs() <= 1e-12 * value.abs().max(1.0) {
            break;
        }
    }
    out
}

/// How a representative motion was started.
enum Found {
    /// From the equilibrium with this kick (0: the equilibrium itself).
    Kick(f64),
    /// By replaying the sweep's continuation path.
    Replayed,
}

/// Simulates a representative point until the sweep's class is found:
/// equilibrium, then kicked starts (the study's `verify_kick`, both signs),
/// then the sweep's own continuation path.
fn find_motion(
    study: &Study,
    knob: Knob,
    class: &str,
    value: f64,
    replay: Option<Vec<f64>>,
) -> Option<(Study, PointResult, Found)> {
    let st = study.with_knob(&knob, value).ok()?;
    let kick = OptimiseSpec::from_study(study)
        .ok()
        .flatten()
        .map_or(VERIFY_KICK, |o| o.verify_kick);
    let c = &st.case;
    let run =
        |init: InitialState| analyse(&c.groups, c.omega, &init, &c.solver, &c.classify, true).ok();
    let mut found: Option<(PointResult, Found)> = None;
    for k in [0.0, kick, -kick] {
        if let Some(r) = run(InitialState::kicked(k)) {
            let matched = r.class.to_string() == class;
            if matched || found.is_none() {
                found = Some((r, Found::Kick(k)));
            }
            if matched {
                break;
            }
        }
    }
    let matched = found
        .as_ref()
        .is_some_and(|(r, _)| r.class.to_string() == class);
    if !matched {
        if let Some(path) = replay {
            if let Some(x0) = continuation_start(&study.case, knob, &path) {
                if let Some(r) = run(InitialState::State(x0)) {
                    if r.class.to_string() == class || found.is_none() {
                        found = Some((r, Found::Replayed));
                    }
                }
            }
        }
    }
    found.map(|(r, f)| (st, r, f))
}

/// One representative motion per regime of the (speed) sweep.
pub(super) fn representatives(out_dir: &Path, sets: &[ResultSet]) -> Option<Section> {
    let set = sets
        .iter()
        .find(|s| s.is_speed_sweep())
        .or_else(|| sets.iter().find(|s| s.sweep().is_some()))?;
    let (sum, rows) = set.sweep()?;
    let knob = sum.sweep.axis.param;
    let params = &sum.parameters;
    let study = match Study::load(Path::new(&params.study_file), &params.overrides) {
        Ok(s) => s,
        Err(e) => {
            return Some(Section {
                id: "motions".into(),
                title: "Representative motions".into(),
                blocks: vec![Block::Para(format!("The study file could not be re-loaded, so no representative motions are shown: {e}"))],
            })
        }
    };
    // Each representative is simulated on its own (in parallel); the blocks
    // keep the order of the list.
    let reps = representative_points(set);
    let blocks: Vec<Block> = reps
        .par_iter()
        .map(|(class, value, direction)| {
            representative_blocks(
                out_dir,
                &study,
                knob,
                sum.sweep.start,
                rows,
                class,
                *value,
                *direction,
            )
        })
        .collect::<Vec<_>>()
        .into_iter()
        .flatten()
        .collect();
    Some(Section {
        id: "motions".into(),
        title: "Representative motions".into(),
        blocks,
    })
}

/// The paragraph and figures of one representative motion (none when it
/// cannot be simulated or written).
#[allow(clippy::too_many_arguments)]
fn representative_blocks(
    out_dir: &Path,
    study: &Study,
    knob: Knob,
    start: Start,
    rows: &[PointRow],
    class: &str,
    value: f64,
    direction: Direction,
) -> Vec<Block> {
    let replay = (start == Start::Continue).then(|| path_to(rows, direction, value));
    let Some((st, r, how)) = find_motion(study, knob, class, value, replay) else {
        return vec![];
    };
    let slug = format!(
        "{}-{}",
        class.replace(' ', "-"),
        thousands(value * 1e4).replace(',', "")
    );
    let dir = out_dir.join("report_points").join(&slug);
    if write_point(&dir, &st, &r).is_err() {
        return vec![];
    }
    let speed = r
        .rpm
        .map(|x| format!("{} rpm, ", rpm(x)))
        .unwrap_or_default();
    let dname = direction.name();
    let note = if r.class.to_string() == class {
        String::new()
    } else {
        format!(" The sweep found {class} here on its run-{dname} path; simulated again the pair settles into {} (coexisting attractors).", r.class)
    };
    let start = match how {
        Found::Replayed => format!("the sweep's run-{dname} path replayed up to this point"),
        Found::Kick(k) => {
            if k == 0.0 {
                "static equilibrium".to_string()
            } else {
                format!("equilibrium with X' + {k}")
            }
        }
    };
    let multipliers = r
        .orbit
        .as_ref()
        .map(|o| {
            let f = &o.floquet;
            format!(
                " Floquet multipliers (period {}): largest modulus {:.4}, nearest the unit circle {:.4}{:+.4}i ({:?}); stability exponent {} per tau.",
                o.period,
                f.max_modulus,
                f.nearest[0],
                f.nearest[1],
                f.nearest_kind,
                signed(f.exponent, 3)
            )
        })
        .unwrap_or_default();
    vec![
        Block::Para(format!(
            "{class}: {speed}Omega = {:.4}, LLE {} per tau ({}), dynamic factor {:.2}, {} (from {start}).{multipliers}{note}",
            r.omega,
            opt(r.lle.as_ref().map(|l| l.per_time), |l| signed(l, 3)),
            match r.lle_method {
                crate::analysis::LleMethod::Floquet => "Floquet",
                crate::analysis::LleMethod::Benettin => "Benettin",
                crate::analysis::LleMethod::None => "not computed",
            },
            r.load.dynamic_factor,
            r.load.impact_regime
        )),
        Block::Row(vec![
            (
                dir.join("phase_portrait.svg"),
                format!("{class}: phase portrait"),
            ),
            (dir.join("poincare.svg"), format!("{class}: Poincaré map")),
            (dir.join("spectrum.svg"), format!("{class}: spectrum of X")),
        ]),
    ]
}

/// Settings and commands that reproduce the results.
pub(super) fn reproduce(sets: &[ResultSet]) -> Section {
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
    let rows: Vec<BranchRow> = crate::results::read_csv(&set.dir.join("branches.csv")).ok()?;
    let title = format!("{} over the Poincaré points of {}", c.study, sum.study);
    let fig = branch_figure(&title, c, &rows, &cloud);
    let out = dir.join("report_points");
    std::fs::create_dir_all(&out).ok()?;
    let stem = out.join(format!("{}-over-{}", c.study, sum.study).replace(['/', ' '], "_"));
    crate::plot::write_figure(&stem, &fig).ok()?;
    Some(stem.with_extension("svg"))
}

/// The continuations: the bifurcation table and the branch figure (over a
/// speed sweep's Poincaré points when the report has one of the same pair).
pub(super) fn continuation(dir: &Path, sets: &[ResultSet]) -> Option<Section> {
    let studies: Vec<(
        &ResultSet,
        &crate::results::continuation::ContinuationReport,
    )> = sets
        .iter()
        .filter_map(|s| match &s.content {
            Content::Continuation(c) => Some((s, c.as_ref())),
            _ => None,
        })
        .collect();
    if studies.is_empty() {
        return None;
    }
    let mut blocks = vec![];
    for (set, c) in studies {
        blocks.push(Block::Para(format!(
            "{}: {} branch(es) of periodic orbits continued over {} = {} .. {}; {} bifurcation(s) located (to {:.0e} in the parameter), multipliers from the monodromy of each orbit.",
            set.rel,
            c.branches.len(),
            c.spec.param.name(),
            sig(c.spec.from, 4),
            sig(c.spec.to, 4),
            c.bifurcations.len(),
            1e-8
        )));
        let rows = c
            .bifurcations
            .iter()
            .map(|b| {
                let mu = b
                    .multipliers
                    .first()
                    .map(|m| format!("{:.4}{:+.4}i", m[0], m[1]))
                    .unwrap_or_default();
                (
                    vec![
                        b.kind.name().to_string(),
                        sig(b.value, 8),
                        format!("{:.6}", b.omega),
                        b.rpm.map(rpm).unwrap_or_else(|| "–".into()),
                        b.period.to_string(),
                        b.branch.to_string(),
                        mu,
                        b.meaning.clone(),
                    ],
                    vec![("data-kind".into(), b.kind.name().to_string())],
                )
            })
            .collect();
        blocks.push(Block::Table {
            header: [
                c.param_label.as_str(),
                "Omega",
                "rpm",
                "period",
                "branch",
                "largest multiplier",
                "meaning",
            ]
            .iter()
            .fold(vec!["bifurcation".to_string()], |mut v, h| {
                v.push(h.to_string());
                v
            }),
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
                caption: "Continued branches: X at the Poincaré section, stable parts as lines, unstable parts as dots, bifurcations as markers (over the speed sweep's Poincaré points, grey, when the report has one).".into(),
            });
        }
    }
    Some(Section {
        id: "bifurcations".into(),
        title: "Bifurcation points".into(),
        blocks,
    })
}

/// The transient runs: figures (the dynamic factor over speed with the
/// steady sweep of the same pair overlaid, when the report has one) and the
/// Campbell diagram.
pub(super) fn runup(dir: &Path, sets: &[ResultSet]) -> Option<Section> {
    let runs: Vec<&ResultSet> = sets
        .iter()
        .filter(|s| matches!(s.content, Content::Runup { .. }))
        .collect();
    if runs.is_empty() {
        return None;
    }
    let mut blocks = vec![];
    for set in runs {
        let Content::Runup { report, cycles } = &set.content else {
            continue;
        };
        let p = &report.spec.profile;
        let knots: Vec<String> = p
            .iter()
            .map(|(t, r)| format!("{} s: {} rpm", sig(*t, 4), rpm(*r)))
            .collect();
        blocks.push(Block::Para(format!(
            "{}: speed profile {} (piecewise linear; the mesh phase is the integral of the mesh frequency); {} mesh cycles, {:.2e} RK4 steps.",
            set.rel,
            knots.join(" → "),
            report.cycles,
            report.steps as f64
        )));
        let steady: Vec<(f64, f64)> = sets
            .iter()
            .find_map(|s| {
                let (_, pts) = s.sweep()?;
                (s.is_speed_sweep()
                    && s.parameters().dimensionless == set.parameters().dimensionless)
                    .then_some(pts)
            })
            .map(|pts| {
                pts.iter()
                    .filter_map(|p| Some((p.point.rpm?, p.point.dynamic_factor?)))
                    .collect()
            })
            .unwrap_or_default();
        let mut fig = set.dir.join("runup.svg");
        if !steady.is_empty() {
            let out = dir.join("report_points");
            let stem = out.join(format!("{}-over-steady", report.study).replace(['/', ' '], "_"));
            let f = crate::results::runup::runup_figure(&report.study, cycles, &steady);
            if std::fs::create_dir_all(&out).is_ok() && crate::plot::write_figure(&stem, &f).is_ok()
            {
                fig = stem.with_extension("svg");
            }
        }
        if fig.is_file() {
            blocks.push(Block::Figure {
                svg: fig,
                caption: "Response envelope and dynamic factor per mesh cycle over the instantaneous speed (the steady sweep's points over it when the report has one).".into(),
            });
        }
        let camp = set.dir.join("campbell.svg");
        if camp.is_file() {
            blocks.push(Block::Figure {
                svg: camp,
                caption: "Campbell diagram: short-time spectrum of X over speed (colour: log amplitude in b); dotted: mesh orders 1, 2, 3 and the natural frequencies.".into(),
            });
        }
    }
    Some(Section {
        id: "runup".into(),
        title: "Transient run".into(),
        blocks,
    })
}
