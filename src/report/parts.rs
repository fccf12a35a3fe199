//! # The report parts of the built-in kinds
//!
//! Owns the [`Part`] of every kind of result set whose sections live in
//! this module ([`super::sections`]): how each reads its folder, which
//! sections it contributes where, and its findings. A kind of the registry
//! lists its parts; a new kind may declare its part in its own module.

use super::content::{
    CalibrationResults, CertifyResults, ContinuationResults, MapResults, OptimiseResults,
    PointResults, RobustResults, RunupResults, SweepResults,
};
use super::{findings, sections, Part, ResultSet, Section};
use std::path::Path;

/// One section at `place`, when there is one.
fn at(place: u32, s: Option<Section>) -> Vec<(u32, Section)> {
    s.map(|s| vec![(place, s)]).unwrap_or_default()
}

fn none(_: &Path, _: &[ResultSet]) -> Vec<(u32, Section)> {
    vec![]
}

/// One operating point (`simulate`).
pub static POINT: Part = Part {
    kind: "point",
    read: PointResults::read,
    sections: none,
    findings: findings::of_point,
};

/// A sweep: the regime table and bifurcation diagram, and one
/// representative motion per regime.
pub static SWEEP: Part = Part {
    kind: "sweep",
    read: SweepResults::read,
    sections: |dir, sets| {
        let mut out = at(20, sections::regimes(sets));
        out.extend(at(90, sections::representatives(dir, sets)));
        out
    },
    findings: findings::of_sweep,
};

/// A stability map.
pub static MAP: Part = Part {
    kind: "map",
    read: MapResults::read,
    sections: |dir, sets| at(30, sections::maps(dir, sets)),
    findings: findings::of_map,
};

/// A plain design optimisation.
pub static OPTIMISE: Part = Part {
    kind: "optimise",
    read: OptimiseResults::read,
    sections: |_, sets| at(40, sections::design(sets)),
    findings: findings::of_design,
};

/// A robust design study.
pub static ROBUST: Part = Part {
    kind: "robust",
    read: RobustResults::read,
    sections: |_, sets| at(50, sections::robust(sets)),
    findings: findings::of_robust,
};

/// A certification.
pub static CERTIFY: Part = Part {
    kind: "certify",
    read: CertifyResults::read,
    sections: |_, sets| at(60, sections::certify(sets)),
    findings: findings::of_certify,
};

/// A calibration.
pub static CALIBRATE: Part = Part {
    kind: "calibrate",
    read: CalibrationResults::read,
    sections: |_, sets| at(65, sections::calibrate(sets)),
    findings: findings::of_calibrate,
};

/// A continuation.
pub static CONTINUATION: Part = Part {
    kind: "continuation",
    read: ContinuationResults::read,
    sections: |dir, sets| at(70, sections::continuation(dir, sets)),
    findings: findings::of_continuation,
};

/// A transient run.
pub static RUNUP: Part = Part {
    kind: "runup",
    read: RunupResults::read,
    sections: |dir, sets| at(80, sections::runup(dir, sets)),
    findings: findings::of_runup,
};
