//! The sagging-conductor element: axial and transverse motion of a tensioned, slightly
//! stiff cable in its vertical plane, with geometrically exact membrane kinematics.
//!
//! ## Kinematics
//!
//! The reference configuration is the straight chord between the supports, X ∈ [0, L]
//! (m). A material point X moves to r(X) = (X + u(X), w(X)): u is the horizontal
//! displacement (m), w the vertical one (m, positive downwards in the sagged state). Each
//! node carries (u, w, θ = dw/dX); in an element of reference length h, u is linear and w
//! the Hermite cubic of [`crate::element`]. With a = 1 + u', b = w', c = w'' (′ = d/dX):
//!
//! ```text
//! stretch    s = |r'| = √(a² + b²)            (current length per reference length)
//! curvature  κ = a c / s³                      (exact for u'' = 0, which holds for linear u)
//! ```
//!
//! The conductor's unstretched length per reference length is ρ (the *stretch ratio*,
//! uniform along the span); the membrane strain of element e is e_e = s̄_e/ρ − 1 with
//! s̄_e = (1/h)∫ s dX the element's current length over its reference length, and the axial
//! force is N_e = EA·e_e (N). The strain energy of the element is
//!
//! ```text
//! U_e = ½ EA ρ h (s̄_e/ρ − 1)²  +  ½ EI ∫ κ² dX
//! ```
//!
//! integrated by four-point Gauss–Legendre quadrature (exact for every polynomial part,
//! see below). The internal force is f = ∂U/∂q and the tangent K_T = ∂²U/∂q² is its exact
//! derivative (checked by a Taylor test):
//!
//! ```text
//! f   = N h ∇s̄ + EI Σ_g w_g h κ Jᵀ∇κ
//! K_T = (EA h/ρ) ∇s̄ ∇s̄ᵀ + N h Σ_g w_g Bᵀ n nᵀ B / s + EI Σ_g w_g h Jᵀ(∇κ∇κᵀ + κ ∇²κ) J
//! ```
//!
//! with t = (a, b)/s the unit tangent, n = (−b, a)/s the unit normal, B = ∂(a, b)/∂q and
//! J = ∂(a, b, c)/∂q (both constant matrices of the element).
//!
//! ## Why this strain measure
//!
//! *Exact stretch rather than von Kármán.* ε = u' + ½w'² is accurate to O(w'²) relative,
//! and a 5 % sag has slopes up to 0.2 at the supports; its error there is of the size of
//! the difference between a catenary and a parabola (0.3 % of the sag at sag/span = 5 %).
//! The exact stretch √((1 + u')² + w'²) is no harder to differentiate and makes the
//! cable part of the element reproduce the elastic catenary itself (tests/statics.rs).
//! The bending curvature a c/s³ is likewise exact for linear u, so the bending stiffness
//! of the sloped end regions is the one of the actual arc (cos⁶ of the slope angle on a
//! vertical displacement) rather than that of the chord.
//!
//! *One membrane strain per element.* With linear u and cubic w, the pointwise stretch
//! varies inside an element in a way no choice of nodal u can cancel; with EA/T ≈ 10⁴ on
//! real conductors that spurious stretching would stiffen every bending of the sagged
//! curve (membrane locking). A cable without axial load carries an axial force that varies
//! only slowly along the span, so the element uses its mean stretch s̄_e: the element's
//! current length over its reference length. This is the least-squares projection of the
//! stretch onto constants, it is free of locking, and it keeps the formulation
//! variational (U_e is a function of the nodal values, K_T its Hessian). Quadratic u would
//! reduce but not remove the locking, at the price of a wider band. The cost is that the
//! static state converges as h² rather than h⁴ (the axial force is piecewise constant):
//! 2.5·10⁻⁶ relative on 100 elements at 5 % sag, 1.6·10⁻⁷ on 400.
//!
//! ## Quadrature
//!
//! Four Gauss points on each element integrate polynomials of degree ≤ 7 exactly. On a
//! straight chord (the taut limit) every integrand is a polynomial of degree ≤ 4, so the
//! element reduces exactly to the taut Hermite element with tension N plus a linear bar;
//! about a sagged state they are polynomials times smooth functions of the slope, which
//! changes by only κh (≲ 10⁻³) across an element, so the rule is exact to far below the
//! discretisation error (the static sag converges as h² to the elastic catenary,
//! tests/statics.rs).
//!
//! ## Mass
//!
//! Mass per reference length μ (kg/m): the consistent Hermite mass on w and, on u, the
//! average of the consistent and lumped bar masses, μh/12·[5 1; 1 5], whose frequency
//! error for axial waves is −(kh)⁴/480 instead of the consistent mass's (kh)²/24.
//!
//! Local order of the element's unknowns: (u₁, w₁, θ₁, u₂, w₂, θ₂).

use crate::element;

/// A vector over the element's unknowns (u₁, w₁, θ₁, u₂, w₂, θ₂).
pub type Vector6 = [f64; 6];
/// A 6×6 element matrix in the local order (u₁, w₁, θ₁, u₂, w₂, θ₂).
pub type Matrix6 = [[f64; 6]; 6];

/// Local positions of the transverse unknowns (w₁, θ₁, w₂, θ₂) in the element vector, in
/// the order of [`element::shape`].
pub const TRANSVERSE: [usize; 4] = [1, 2, 4, 5];
/// Local positions of the axial unknowns (u₁, u₂).
pub const AXIAL: [usize; 2] = [0, 3];

/// Four-point Gauss–Legendre rule on [0, 1]: (ξ, weight), weights summing to 1.
pub fn gauss4() -> [(f64, f64); 4] {
    let r = (6.0f64 / 5.0).sqrt();
    let a = ((3.0 - 2.0 * r) / 7.0).sqrt();
    let b = ((3.0 + 2.0 * r) / 7.0).sqrt();
    let wa = (18.0 + 30f64.sqrt()) / 36.0;
    let wb = (18.0 - 30f64.sqrt()) / 36.0;
    let map = |x: f64, w: f64| (0.5 * (1.0 + x), 0.5 * w);
    [map(-b, wb), map(-a, wa), map(a, wa), map(b, wb)]
}

/// Section and reference data of the conductor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Axial rigidity EA (N).
    pub axial_rigidity_n: f64,
    /// Flexural rigidity EI (N m²).
    pub flexural_rigidity_nm2: f64,
    /// ρ − 1, with ρ the stretch ratio (unstretched length per unit reference length):
    /// negative for a stretched straight chord, positive once sag makes the conductor
    /// longer than its span. Held apart from 1 so that the strain (s̄ − ρ)/ρ keeps its
    /// digits when EA is many thousand times the tension.
    pub unstretched_excess: f64,
}

impl Section {
    /// The stretch ratio ρ = 1 + [`Section::unstretched_excess`].
    pub fn stretch_ratio(&self) -> f64 {
        1.0 + self.unstretched_excess
    }

    /// Membrane strain (s̄ − ρ)/ρ for a mean stretch given as s̄ − 1.
    pub fn strain(&self, mean_stretch_minus_one: f64) -> f64 {
        (mean_stretch_minus_one - self.unstretched_excess) / self.stretch_ratio()
    }
}

/// s − 1 = (2u' + u'² + b²)/(s + 1) for a = 1 + u', without the cancellation of s − 1.
fn stretch_minus_one(up: f64, b: f64, s: f64) -> f64 {
    (up * (2.0 + up) + b * b) / (s + 1.0)
}

/// Everything the element gives at one state.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Mean stretch s̄: current length over reference length.
    pub mean_stretch: f64,
    /// Axial force N = EA (s̄/ρ − 1) (N), tension positive.
    pub axial_force_n: f64,
    /// Mean cosine of the slope angle over the element, Σ w_g t_x (the horizontal share of N).
    pub mean_cosine: f64,
    /// Strain energy U_e (J).
    pub energy_j: f64,
    /// Internal force ∂U/∂q (N, N m for θ).
    pub force: Vector6,
    /// ∂f/∂ρ: how the internal force changes with the stretch ratio (N).
    pub force_rho: Vector6,
    /// Tangent stiffness ∂²U/∂q², when asked for.
    pub tangent: Option<Matrix6>,
}

/// Rows of ∂b/∂q and ∂c/∂q at ξ (b = w', c = w''); ∂a/∂q is (−1/h, 0, 0, 1/h, 0, 0).
fn rows(xi: f64, h: f64) -> (Vector6, Vector6) {
    let d1 = element::shape_dx(xi, h);
    let d2 = element::shape_dxx(xi, h);
    let mut db = [0.0; 6];
    let mut dc = [0.0; 6];
    for (k, &p) in TRANSVERSE.iter().enumerate() {
        db[p] = d1[k];
        dc[p] = d2[k];
    }
    (db, dc)
}

fn axial_row(h: f64) -> Vector6 {
    [-1.0 / h, 0.0, 0.0, 1.0 / h, 0.0, 0.0]
}

fn dot(a: &Vector6, b: &Vector6) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Curvature κ = a c / (a² + b²)^{3/2}, its gradient and Hessian in (a, b, c).
pub fn curvature(a: f64, b: f64, c: f64) -> (f64, [f64; 3], [[f64; 3]; 3]) {
    let s2 = a * a + b * b;
    let s = s2.sqrt();
    let i3 = 1.0 / (s2 * s);
    let i5 = i3 / s2;
    let i7 = i5 / s2;
    let k = a * c * i3;
    let g = [
        c * i5 * (b * b - 2.0 * a * a),
        -3.0 * a * b * c * i5,
        a * i3,
    ];
    let haa = c * a * i7 * (6.0 * a * a - 9.0 * b * b);
    let hab = c * b * i7 * (12.0 * a * a - 3.0 * b * b);
    let hbb = -3.0 * a * c * i7 * (a * a - 4.0 * b * b);
    let hac = i5 * (b * b - 2.0 * a * a);
    let hbc = -3.0 * a * b * i5;
    (k, g, [[haa, hab, hac], [hab, hbb, hbc], [hac, hbc, 0.0]])
}

/// Evaluates the element of reference length `h` (m) at local displacements `q`.
pub fn evaluate(h: f64, q: &Vector6, sec: &Section, tangent: bool) -> Response {
    let ea = sec.axial_rigidity_n;
    let ei = sec.flexural_rigidity_nm2;
    let rho = sec.stretch_ratio();
    let da = axial_row(h);
    let up = (q[3] - q[0]) / h;
    let a = 1.0 + up;
    let mut s_bar_m1 = 0.0;
    let mut cos_bar = 0.0;
    let mut grad_s = [0.0; 6];
    let mut hess_s = [[0.0; 6]; 6];
    let mut bend_energy = 0.0;
    let mut f_bend = [0.0; 6];
    let mut k_bend = [[0.0; 6]; 6];
    for (xi, wg) in gauss4() {
        let (db, dc) = rows(xi, h);
        let b = dot(&db, q);
        let c = dot(&dc, q);
        let s = (a * a + b * b).sqrt();
        let (tx, ty) = (a / s, b / s);
        s_bar_m1 += wg * stretch_minus_one(up, b, s);
        cos_bar += wg * tx;
        let bt: Vector6 = std::array::from_fn(|i| tx * da[i] + ty * db[i]);
        for i in 0..6 {
            grad_s[i] += wg * bt[i];
        }
        let (kappa, gk, hk) = curvature(a, b, c);
        bend_energy += wg * h * 0.5 * ei * kappa * kappa;
        let jg: Vector6 = std::array::from_fn(|i| gk[0] * da[i] + gk[1] * db[i] + gk[2] * dc[i]);
        for i in 0..6 {
            f_bend[i] += wg * h * ei * kappa * jg[i];
        }
        if tangent {
            let bn: Vector6 = std::array::from_fn(|i| -ty * da[i] + tx * db[i]);
            let rowsj = [&da, &db, &dc];
            // J_i = (da_i, db_i, dc_i); Jᵀ H J with H the 3×3 Hessian of κ
            let jv = |i: usize| [rowsj[0][i], rowsj[1][i], rowsj[2][i]];
            for i in 0..6 {
                let ji = jv(i);
                for j in 0..=i {
                    let jj = jv(j);
                    let mut quad = 0.0;
                    for p in 0..3 {
                        for r in 0..3 {
                            quad += ji[p] * hk[p][r] * jj[r];
                        }
                    }
                    hess_s[i][j] += wg * bn[i] * bn[j] / s;
                    k_bend[i][j] += wg * h * ei * (jg[i] * jg[j] + kappa * quad);
                }
            }
        }
    }
    let strain = sec.strain(s_bar_m1);
    let s_bar = 1.0 + s_bar_m1;
    let n = ea * strain;
    let mut force = [0.0; 6];
    let mut force_rho = [0.0; 6];
    for i in 0..6 {
        force[i] = n * h * grad_s[i] + f_bend[i];
        force_rho[i] = -ea * s_bar / (rho * rho) * h * grad_s[i];
    }
    let tangent = tangent.then(|| {
        let mut k = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..=i {
                let v = ea * h / rho * grad_s[i] * grad_s[j] + n * h * hess_s[i][j] + k_bend[i][j];
                k[i][j] = v;
                k[j][i] = v;
            }
        }
        k
    });
    Response {
        mean_stretch: s_bar,
        axial_force_n: n,
        mean_cosine: cos_bar,
        energy_j: 0.5 * ea * rho * h * strain * strain + bend_energy,
        force,
        force_rho,
        tangent,
    }
}

/// The element's mean stretch minus one, s̄ − 1, and its gradient ∇s̄ at `q`.
pub fn mean_stretch(h: f64, q: &Vector6) -> (f64, Vector6) {
    let da = axial_row(h);
    let up = (q[3] - q[0]) / h;
    let a = 1.0 + up;
    let mut s_bar_m1 = 0.0;
    let mut grad = [0.0; 6];
    for (xi, wg) in gauss4() {
        let (db, _) = rows(xi, h);
        let b = dot(&db, q);
        let s = (a * a + b * b).sqrt();
        s_bar_m1 += wg * stretch_minus_one(up, b, s);
        for i in 0..6 {
            grad[i] += wg * (a * da[i] + b * db[i]) / s;
        }
    }
    (s_bar_m1, grad)
}

/// The axial strain u' that gives the element the mean stretch 1 + `target` with the
/// transverse values (w, θ) of `q` (Newton on the monotone s̄(u')).
pub fn axial_strain_for_stretch(h: f64, q: &Vector6, target: f64) -> f64 {
    let slopes: [f64; 4] = std::array::from_fn(|g| dot(&rows(gauss4()[g].0, h).0, q));
    let mean_b2: f64 = gauss4()
        .iter()
        .zip(&slopes)
        .map(|((_, w), b)| w * b * b)
        .sum();
    // start from s̄ ≈ a + ⟨b²⟩/2a, i.e. a² ≈ (1 + target)² − ⟨b²⟩
    let mut up = ((1.0 + target).powi(2) - mean_b2).max(0.25).sqrt() - 1.0;
    for _ in 0..30 {
        let a = 1.0 + up;
        let (mut f, mut df) = (-target, 0.0);
        for ((_, w), b) in gauss4().iter().zip(&slopes) {
            let s = (a * a + b * b).sqrt();
            f += w * stretch_minus_one(up, *b, s);
            df += w * a / s;
        }
        let step = f / df;
        up -= step;
        if step.abs() <= 1e-17 {
            break;
        }
    }
    up
}

/// What the tangent of one element at a fixed state needs, kept to evaluate the tangent
/// quadratic form of many perturbations (one per mode) cheaply.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearisation {
    /// Reference length h (m).
    pub h: f64,
    /// Axial force N (N).
    pub axial_force_n: f64,
    /// EA/ρ (N).
    pub axial_stiffness_n: f64,
    /// EI (N m²).
    pub flexural_rigidity_nm2: f64,
    /// Per Gauss point: (t_x, t_y, 1/s, κ, ∇κ (3), ∇²κ (aa, ab, ac, bb, bc)).
    points: [[f64; 12]; 4],
}

impl Linearisation {
    /// The linearisation of the element of reference length `h` (m) at state `q`.
    pub fn new(h: f64, q: &Vector6, sec: &Section) -> Linearisation {
        let up = (q[3] - q[0]) / h;
        let a = 1.0 + up;
        let mut s_bar_m1 = 0.0;
        let mut points = [[0.0; 12]; 4];
        for (g, (xi, wg)) in gauss4().into_iter().enumerate() {
            let (db, dc) = rows(xi, h);
            let b = dot(&db, q);
            let c = dot(&dc, q);
            let s = (a * a + b * b).sqrt();
            s_bar_m1 += wg * stretch_minus_one(up, b, s);
            let (kappa, gk, hk) = curvature(a, b, c);
            points[g] = [
                a / s,
                b / s,
                1.0 / s,
                kappa,
                gk[0],
                gk[1],
                gk[2],
                hk[0][0],
                hk[0][1],
                hk[0][2],
                hk[1][1],
                hk[1][2],
            ];
        }
        Linearisation {
            h,
            axial_force_n: sec.axial_rigidity_n * sec.strain(s_bar_m1),
            axial_stiffness_n: sec.axial_rigidity_n / sec.stretch_ratio(),
            flexural_rigidity_nm2: sec.flexural_rigidity_nm2,
            points,
        }
    }

    /// dqᵀ K_T dq, evaluated from the slopes and curvatures of `dq` rather than from K_T's
    /// entries (which cancel for a smooth dq): the axial stiffness on the mean stretch,
    /// the tension on the normal slope, bending on the linearised curvature.
    pub fn energy(&self, dq: &Vector6) -> f64 {
        let h = self.h;
        let da = (dq[3] - dq[0]) / h;
        let chord = (dq[4] - dq[1]) / h;
        let (t1, t2) = (dq[2], dq[5]);
        let mut ds_bar = 0.0;
        let mut geometric = 0.0;
        let mut bending = 0.0;
        for ((xi, wg), p) in gauss4().into_iter().zip(&self.points) {
            let [tx, ty, inv_s, kappa, ga, gb, gc, haa, hab, hac, hbb, hbc] = *p;
            // first-difference forms of the perturbation's slope and curvature
            let x2 = xi * xi;
            let db = 6.0 * (xi - x2) * chord
                + (1.0 - 4.0 * xi + 3.0 * x2) * t1
                + (3.0 * x2 - 2.0 * xi) * t2;
            let dc =
                ((6.0 - 12.0 * xi) * chord - (4.0 - 6.0 * xi) * t1 - (2.0 - 6.0 * xi) * t2) / h;
            ds_bar += wg * (tx * da + ty * db);
            let dn = -ty * da + tx * db;
            geometric += wg * dn * dn * inv_s;
            let lin = ga * da + gb * db + gc * dc;
            let quad = haa * da * da
                + hbb * db * db
                + 2.0 * (hab * da * db + hac * da * dc + hbc * db * dc);
            bending += wg * (lin * lin + kappa * quad);
        }
        h * (self.axial_stiffness_n * ds_bar * ds_bar
            + self.axial_force_n * geometric
            + self.flexural_rigidity_nm2 * bending)
    }
}

/// The tangent quadratic form dqᵀ K_T dq of the element at `q` (see
/// [`Linearisation::energy`]).
pub fn tangent_energy(h: f64, q: &Vector6, sec: &Section, dq: &Vector6) -> f64 {
    Linearisation::new(h, q, sec).energy(dq)
}

/// Element mass (kg, kg m, kg m²) for mass `mu` (kg/m) per reference length: consistent
/// Hermite mass on w, averaged consistent/lumped bar mass on u, no u–w coupling.
pub fn mass(h: f64, mu: f64) -> Matrix6 {
    let mw = element::mass(h, mu);
    let mut m = [[0.0; 6]; 6];
    for (i, &p) in TRANSVERSE.iter().enumerate() {
        for (j, &r) in TRANSVERSE.iter().enumerate() {
            m[p][r] = mw[i][j];
        }
    }
    let c = mu * h / 12.0;
    m[0][0] = 5.0 * c;
    m[3][3] = 5.0 * c;
    m[0][3] = c;
    m[3][0] = c;
    m
}

/// Consistent load of a uniform downward weight `q` (N/m) per reference length (N, N m).
pub fn uniform_load(h: f64, q: f64) -> Vector6 {
    [
        0.0,
        q * h / 2.0,
        q * h * h / 12.0,
        0.0,
        q * h / 2.0,
        -q * h * h / 12.0,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_state() -> (f64, Vector6, Section) {
        // a sloped, stretched, bent element: slopes ≈ 0.2, strain ≈ 1e-3
        let h = 0.6;
        let q = [0.013, 0.31, 0.21, -0.004, 0.42, 0.16];
        let sec = Section {
            axial_rigidity_n: 2.0e5,
            flexural_rigidity_nm2: 35.0,
            unstretched_excess: 0.02,
        };
        (h, q, sec)
    }

    fn direction() -> Vector6 {
        [0.3, -0.7, 0.45, -0.2, 0.9, -0.35]
    }

    #[test]
    fn gauss_rule_is_exact_to_degree_seven() {
        for p in 0..=7 {
            let s: f64 = gauss4().iter().map(|(x, w)| w * x.powi(p)).sum();
            assert!((s - 1.0 / (p as f64 + 1.0)).abs() < 1e-15, "degree {p}");
        }
    }

    #[test]
    fn curvature_derivatives_match_finite_differences() {
        let y = [1.01, 0.17, 0.43];
        let (_, g, hmat) = curvature(y[0], y[1], y[2]);
        let d = 1e-6;
        for p in 0..3 {
            let mut yp = y;
            let mut ym = y;
            yp[p] += d;
            ym[p] -= d;
            let (kp, gp, _) = curvature(yp[0], yp[1], yp[2]);
            let (km, gm, _) = curvature(ym[0], ym[1], ym[2]);
            assert!(((kp - km) / (2.0 * d) - g[p]).abs() < 1e-8);
            for r in 0..3 {
                assert!(((gp[r] - gm[r]) / (2.0 * d) - hmat[r][p]).abs() < 1e-7);
            }
        }
    }

    /// Taylor test: the remainder of a first-order expansion falls as h² when the
    /// derivative is right (and only as h when it is wrong).
    fn taylor_remainders(f: impl Fn(f64) -> f64, slope: f64) -> Vec<f64> {
        [1e-3, 5e-4, 2.5e-4, 1.25e-4]
            .iter()
            .map(|&e| (f(e) - f(0.0) - e * slope).abs())
            .collect()
    }

    fn assert_second_order(r: &[f64]) {
        // observed order log₂(r_k / r_{k+1}) of the last pair: 2 for a right derivative
        let n = r.len();
        let order = (r[n - 2] / r[n - 1]).log2();
        assert!(
            (order - 2.0).abs() < 0.1,
            "remainders {r:?}: observed order {order} is not the 2 of an h² remainder"
        );
    }

    #[test]
    fn internal_force_is_the_gradient_of_the_energy() {
        let (h, q, sec) = sample_state();
        let d = direction();
        let base = evaluate(h, &q, &sec, false);
        let at = |e: f64| {
            let qe: Vector6 = std::array::from_fn(|i| q[i] + e * d[i]);
            evaluate(h, &qe, &sec, false).energy_j
        };
        assert_second_order(&taylor_remainders(at, dot(&base.force, &d)));
    }

    #[test]
    fn tangent_is_the_derivative_of_the_internal_force() {
        let (h, q, sec) = sample_state();
        let d = direction();
        let base = evaluate(h, &q, &sec, true);
        let k = base.tangent.unwrap();
        let kd: Vector6 = std::array::from_fn(|i| dot(&k[i], &d));
        for i in 0..6 {
            let at = |e: f64| {
                let qe: Vector6 = std::array::from_fn(|j| q[j] + e * d[j]);
                evaluate(h, &qe, &sec, false).force[i]
            };
            assert_second_order(&taylor_remainders(at, kd[i]));
        }
        // and ∂f/∂ρ
        let at = |e: f64| {
            let s = Section {
                unstretched_excess: sec.unstretched_excess + e * 0.01,
                ..sec
            };
            evaluate(h, &q, &s, false).force[4]
        };
        assert_second_order(&taylor_remainders(at, 0.01 * base.force_rho[4]));
    }

    #[test]
    fn tangent_energy_equals_the_quadratic_form_of_the_tangent() {
        let (h, q, sec) = sample_state();
        let d = direction();
        let k = evaluate(h, &q, &sec, true).tangent.unwrap();
        let quad: f64 = (0..6).map(|i| d[i] * dot(&k[i], &d)).sum();
        let e = tangent_energy(h, &q, &sec, &d);
        assert!((quad - e).abs() < 1e-12 * quad.abs(), "{quad} vs {e}");
    }

    #[test]
    fn straight_element_is_the_taut_hermite_element_plus_a_bar() {
        let (h, ea, ei, t) = (0.37, 3.0e6, 23.0, 910.0);
        let sec = Section {
            axial_rigidity_n: ea,
            flexural_rigidity_nm2: ei,
            unstretched_excess: 1.0 / (1.0 + t / ea) - 1.0,
        };
        let r = evaluate(h, &[0.0; 6], &sec, true);
        assert!((r.axial_force_n - t).abs() < 1e-9 * t);
        let k = r.tangent.unwrap();
        let kw = element::stiffness(h, ei, t);
        for (i, &p) in TRANSVERSE.iter().enumerate() {
            for (j, &s) in TRANSVERSE.iter().enumerate() {
                assert!((k[p][s] - kw[i][j]).abs() < 1e-9 * kw[0][0], "{p},{s}");
            }
            for &s in &AXIAL {
                assert!(k[p][s].abs() < 1e-9 * kw[0][0]);
            }
        }
        let bar = ea / sec.stretch_ratio() / h;
        assert!((k[0][0] - bar).abs() < 1e-12 * bar && (k[0][3] + bar).abs() < 1e-12 * bar);
    }

    #[test]
    fn rigid_motions_have_no_energy_and_the_free_element_exactly_three() {
        let (h, _, sec) = sample_state();
        let sec = Section {
            unstretched_excess: 0.0,
            ..sec
        };
        // a finite rigid rotation by φ about node 1, plus a translation
        let phi: f64 = 0.3;
        let (cx, cy) = (0.2, -0.1);
        // u = X(cos φ − 1) + cx, w = X sin φ + cy, so θ = dw/dX = sin φ
        let q = [
            cx,
            cy,
            phi.sin(),
            h * (phi.cos() - 1.0) + cx,
            h * phi.sin() + cy,
            phi.sin(),
        ];
        let r = evaluate(h, &q, &sec, false);
        assert!(r.energy_j.abs() < 1e-20, "{}", r.energy_j);
        assert!(r.force.iter().all(|f| f.abs() < 1e-9));
        // stress-free straight element: the tangent has exactly three zero eigenvalues
        let k = evaluate(h, &[0.0; 6], &sec, true).tangent.unwrap();
        let rank = numeric_rank(k);
        assert_eq!(rank, 3);
    }

    fn numeric_rank(mut a: Matrix6) -> usize {
        // Gaussian elimination with full pivoting
        let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut rank = 0;
        let mut used_r = [false; 6];
        let mut used_c = [false; 6];
        for _ in 0..6 {
            let mut best = (0.0, 0, 0);
            for i in (0..6).filter(|&i| !used_r[i]) {
                for j in (0..6).filter(|&j| !used_c[j]) {
                    if a[i][j].abs() > best.0 {
                        best = (a[i][j].abs(), i, j);
                    }
                }
            }
            if best.0 <= 1e-10 * scale {
                break;
            }
            let (_, p, c) = best;
            used_r[p] = true;
            used_c[c] = true;
            rank += 1;
            for i in 0..6 {
                if i != p {
                    let f = a[i][c] / a[p][c];
                    for j in 0..6 {
                        a[i][j] -= f * a[p][j];
                    }
                }
            }
        }
        rank
    }

    #[test]
    fn mass_and_load_carry_the_element_weight() {
        let (h, mu) = (0.5, 2.0);
        let m = mass(h, mu);
        let ones_w = [0.0, 1.0, 0.0, 0.0, 1.0, 0.0];
        let ones_u = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0];
        let quad = |v: &Vector6| -> f64 { (0..6).map(|i| v[i] * dot(&m[i], v)).sum() };
        assert!((quad(&ones_w) - mu * h).abs() < 1e-14);
        assert!((quad(&ones_u) - mu * h).abs() < 1e-14);
        let f = uniform_load(h, 9.0);
        assert!((f[1] + f[4] - 9.0 * h).abs() < 1e-14);
    }
}
