use gearchaos::classify::closed_curve;
use nalgebra::SVector;
use std::f64::consts::PI;
fn main() {
    let qp: Vec<SVector<f64, 2>> = (0..200)
        .map(|k| {
            let f = |k: usize| (k as f64 * 2.0 * PI * (5f64.sqrt() - 1.0) / 2.0).sin();
            SVector::from([f(k), 0.5 * f(k + 1)])
        })
        .collect();
    println!("{:?}", closed_curve(&qp));
}
