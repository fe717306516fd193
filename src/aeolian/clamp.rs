//! Bending at the clamp: the curvature of the finite-element mode at a support, the
//! differential displacement Y_b at x_b from it, and the Poffenberger–Swart stress.
//!
//! * Outer-wire bending strain from the FE curvature: ε = (d/2)|w''(0)|, d the outer
//!   wire's diameter (the wires bend about their own axes once they slip).
//! * Poffenberger–Swart (1965), in the form of the EPRI Orange Book as coded by pallas-dohl
//!   (`damage.fictive_stress_xyb`): σ_a = K·Y_b, K = E d p²/(4(e^{−p x_b} − 1 + p x_b)),
//!   p = √(T/EI), with Y_b the **peak-to-peak** differential displacement at x_b from the
//!   last point of contact. (It is the static boundary layer w = κ(e^{−px} − 1 + px)/p²
//!   read backwards: κ from Y_b/2, then σ = E (d/2) κ; the test checks the two agree.)
//! * The closed form it is checked against: near a clamp, far from the other end, the
//!   tensioned beam m ẅ + EI w'''' − T w'' = 0 vibrating at ω has
//!   w = C [sin bx − (b/a)(cos bx − e^{−ax})], a,b = √(√(q² + r) ± q), q = T/(2EI),
//!   r = mω²/EI, whose far-field amplitude is C√(1 + b²/a²) and whose clamp curvature is
//!   w''(0) = C b(a² + b²)/a.

use crate::element;
use crate::fe::System;
use std::f64::consts::PI;

/// Curvature w''(x) (1/m) at a clamped support of the mode `u` vibrating at ω² =
/// `omega2` (rad²/s²), for a conductor of tension `tension_n` (N), bending stiffness
/// `ei_nm2` (N m²) and mass `m_kg_m` (kg/m): `left` for x = 0, else x = L.
///
/// Read from the support's reaction moment, not from the element's second derivative: the
/// rotation row of the support element's (K − ω²M) u_e is the weak form's boundary term
/// ∓EI w''(support), which converges as fast as the frequencies (the element's w'' is
/// of lower order), on cubic and quintic elements alike. Assumes no device inside the
/// support's element (devices sit on nodes unless `[mesh] align_to_devices = false`). On
/// a sagged system the row is the support element's own: its tangent and mass about the
/// static state, with the axial unknowns and the bubble (tension and EI then come from the
/// linearisation, not from the arguments), and the moment is divided by the
/// linearisation's EI₀/ρ.
pub fn support_curvature(
    sys: &System,
    u: &[f64],
    left: bool,
    tension_n: f64,
    ei_nm2: f64,
    m_kg_m: f64,
    omega2: f64,
) -> f64 {
    let e = if left { 0 } else { sys.mesh.elements() - 1 };
    if let Some(p) = &sys.prestress {
        let at = |d: Option<usize>| d.map_or(0.0, |i| u[i]);
        let mu = p.mass_per_reference_length_kg_m;
        // θ₁ and θ₂ are rows 2 and 5 of both frame elements' local order
        let row = if left { 2 } else { 5 };
        let dynamic_row = |k: &[f64], m: &[f64], z: &[f64]| -> f64 {
            (0..z.len()).map(|j| (k[j] - omega2 * m[j]) * z[j]).sum()
        };
        let (r, ei) = match p.elements.get(e) {
            Some(lin) => {
                let z = sys.dofs.frame_dofs_with_bubble(e).map(at);
                let mm = lin.mass_with_bubble(mu);
                (
                    dynamic_row(&lin.tangent[row], &mm[row], &z),
                    lin.flexural_rigidity_nm2,
                )
            }
            None => {
                let lin = &p.quintic[e];
                let z = sys.dofs.frame_dofs_quintic(e).map(at);
                let mm = lin.mass(mu);
                (
                    dynamic_row(&lin.tangent[row], &mm[row], &z),
                    lin.flexural_rigidity_nm2,
                )
            }
        };
        return if left { -r / ei } else { r / ei };
    }
    // the support element's own matrices (cubic or quintic) on its local values; θ₁ and θ₂
    // are rows 1 and 3 of both elements' local order
    let h = sys.mesh.element_length(e);
    let kind = sys.dofs.element;
    let k = kind.stiffness(h, ei_nm2, tension_n);
    let mm = kind.mass(h, m_kg_m);
    let v = sys.local_values(u, e);
    let row = if left { 1 } else { 3 };
    let r: f64 = (0..element::LOCAL)
        .map(|j| (k[row][j] - omega2 * mm[row][j]) * v[j])
        .sum();
    if left {
        -r / ei_nm2
    } else {
        r / ei_nm2
    }
}

/// The boundary-layer wavenumbers (a, b) (1/m) of a tensioned beam at `f_hz`: the
/// evanescent e^{−ax} and the travelling sin bx.
pub fn wavenumbers(f_hz: f64, tension_n: f64, ei_nm2: f64, m_kg_m: f64) -> (f64, f64) {
    let q = tension_n / (2.0 * ei_nm2);
    let r = m_kg_m * (2.0 * PI * f_hz).powi(2) / ei_nm2;
    let s = (q * q + r).sqrt();
    ((s + q).sqrt(), (s - q).sqrt())
}

/// The closed-form displacement at distance `x` (m) from a clamp, for far-field antinode
/// amplitude `y_max` (m) and wavenumbers (a, b) from [`wavenumbers`].
pub fn clamp_displacement(x: f64, y_max: f64, a: f64, b: f64) -> f64 {
    let c = y_max / (1.0 + (b / a).powi(2)).sqrt();
    c * ((b * x).sin() - b / a * ((b * x).cos() - (-a * x).exp()))
}

/// The closed-form clamp curvature |w''(0)| (1/m) for far-field amplitude `y_max` (m).
pub fn clamp_curvature(y_max: f64, a: f64, b: f64) -> f64 {
    let c = y_max / (1.0 + (b / a).powi(2)).sqrt();
    c * b * (a * a + b * b) / a
}

/// Poffenberger–Swart stress amplitude σ_a (Pa) from the peak-to-peak differential
/// displacement `yb_pp_m` (m) at `xb_m` (m), tension (N), bending stiffness EI (N m²),
/// outer wire diameter (m) and modulus (Pa).
pub fn poffenberger_swart_pa(
    yb_pp_m: f64,
    xb_m: f64,
    tension_n: f64,
    ei_nm2: f64,
    wire_d_m: f64,
    wire_e_pa: f64,
) -> f64 {
    let p = (tension_n / ei_nm2).sqrt();
    let px = p * xb_m;
    // e^{−px} − 1 + px without cancellation for small px
    let den = (-px).exp_m1() + px;
    wire_e_pa * wire_d_m * p * p * yb_pp_m / (4.0 * den)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poffenberger_swart_is_the_static_boundary_layer_read_backwards() {
        let (t, ei, d, e, xb): (f64, f64, f64, f64, f64) = (28e3, 43.0, 0.00444, 69e9, 0.089);
        let kappa = 2e-3; // 1/m at the clamp
        let p = (t / ei).sqrt();
        // w(x) = κ(e^{−px} − 1 + px)/p² has w(0) = w'(0) = 0 and w''(0) = κ
        let yb = kappa * ((-p * xb).exp() - 1.0 + p * xb) / (p * p);
        let sigma = poffenberger_swart_pa(2.0 * yb, xb, t, ei, d, e);
        assert!((sigma / (e * d / 2.0 * kappa) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn closed_form_satisfies_the_beam_equation_and_the_clamp() {
        let (f, t, ei, m) = (20.0, 28e3, 1500.0, 1.628);
        let (a, b) = wavenumbers(f, t, ei, m);
        // characteristic equation EI k⁴ − T k² − mω² = 0 for k = a, and k = ib
        let w2 = (2.0 * PI * f).powi(2);
        assert!((ei * a.powi(4) - t * a * a - m * w2).abs() < 1e-9 * m * w2);
        assert!((ei * b.powi(4) + t * b * b - m * w2).abs() < 1e-9 * m * w2);
        let h = 1e-4;
        let w = |x: f64| clamp_displacement(x, 1.0, a, b);
        assert!(w(0.0).abs() < 1e-15);
        assert!(((w(h) - w(-h)) / (2.0 * h)).abs() < 1e-6);
        let curv = (w(h) - 2.0 * w(0.0) + w(-h)) / (h * h);
        assert!((curv / clamp_curvature(1.0, a, b) - 1.0).abs() < 1e-5);
    }
}
