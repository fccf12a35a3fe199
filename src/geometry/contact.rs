//! Stiffness variation from the length of the lines of contact in the plane
//! of action (Maatar & Velex 1996; the contact ratios of ISO 21771): swept
//! directly and as closed-form Fourier coefficients.

use std::f64::consts::PI;

/// Normalised total length of the lines of contact, `L(t) / L_mean`, at
/// mesh-cycle fraction `t` (one base pitch per unit), swept directly: in the
/// plane of action (lengths in base pitches) the lines `x = t + k - y` cross
/// the field `0 <= x <= eps_alpha`, `0 <= y <= eps_beta`. For a spur pair
/// (`eps_beta = 0`) it is the number of pairs in contact.
pub fn contact_line_length(eps_alpha: f64, eps_beta: f64, t: f64) -> f64 {
    let kmin = (-(eps_alpha + eps_beta + 2.0)).floor() as i64;
    let kmax = (eps_alpha + eps_beta + 2.0).ceil() as i64;
    if eps_beta <= 0.0 {
        let n = (kmin..=kmax)
            .filter(|k| {
                let s = t + *k as f64;
                (0.0..eps_alpha).contains(&s)
            })
            .count();
        return n as f64 / eps_alpha;
    }
    let mut len = 0.0;
    for k in kmin..=kmax {
        let s = t + k as f64;
        let lo = (s - eps_alpha).max(0.0);
        let hi = s.min(eps_beta);
        len += (hi - lo).max(0.0);
    }
    len / (eps_alpha * eps_beta)
}

/// Fourier coefficients `(a_n, b_n)`, n = 1..=order, of the normalised
/// contact-line length over one mesh cycle (`a_n cos(n w t) + b_n sin(n w t)`),
/// in closed form (Maatar & Velex 1996):
/// `2 sin(n pi ea) sin(n pi eb) / (n^2 pi^2 ea eb) cos(n pi (ea + eb) - n w t)`;
/// the spur limit (`eb -> 0`) is `2 sin(n pi ea) / (n pi ea)`.
pub fn contact_harmonics(eps_alpha: f64, eps_beta: f64, order: usize) -> (Vec<f64>, Vec<f64>) {
    (1..=order)
        .map(|n| {
            let nf = n as f64;
            let sa = (nf * PI * eps_alpha).sin() / (nf * PI * eps_alpha);
            let sb = if eps_beta > 0.0 {
                (nf * PI * eps_beta).sin() / (nf * PI * eps_beta)
            } else {
                1.0
            };
            let c = 2.0 * sa * sb;
            let phase = nf * PI * (eps_alpha + eps_beta);
            (c * phase.cos(), c * phase.sin())
        })
        .unzip()
}
