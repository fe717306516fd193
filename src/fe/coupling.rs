//! A point of the conductor seen through the shape functions of its element, and the
//! blocks the devices at such points add to the system.
//!
//! A device at x couples through its host element's shape functions N(x) (cubic Hermite,
//! or the quintic's with its bubbles: [`crate::element::Kind`]), so that the conductor's
//! displacement under it is w(x) = N(x)·u_e; it need not sit on a node:
//!
//! ```text
//! in-span mass m_i:            M_ee += m_i N Nᵀ
//! absorber spring k (and c):   K += k [N Nᵀ  −N; −Nᵀ  1]   on (u_e, y)
//! absorber mass m_d:           M_yy += m_d
//! axial (sagged span only):    M_uu += (m_i + m_d) L Lᵀ,  L = (1 − ξ, ξ) on (u₁, u₂)
//! ```
//!
//! On the sagged span the whole device rides with its clamp along the conductor, so its
//! mass moves in u too, through the element's linear axial interpolation; vertically the
//! absorber's mass moves on its spring.
//!
//! A **Stockbridge damper** at x ([`ClampCoupling`]) adds its clamp mass as an in-span mass
//! and, per arm, the arm's own matrices ([`crate::aeolian::impedance::Arm::matrices`]: the
//! messenger as one cantilever beam, the counterweight on its tip) on the arm's local
//! unknowns q = (w_b, θ_b, w_t, θ_t). The base moves with the conductor: w_b = N(x)·u_e and
//! θ_b = ±N'(x)·u_e (+ for the arm towards +x; the arm towards −x measures its rotation
//! along −x), the tip's (w_t, θ_t) are the damper's own unknowns ([`DofMap::stockbridge`]).
//! So q = T u and the arm adds Tᵀ K_a T to K and Tᵀ M_a T to M; its loss goes to the
//! separate matrices the harmonic (hysteretic, Σ η Tᵀ K_a T) and transient (equivalent
//! viscous, [`crate::aeolian::impedance::Arm::equivalent_damping`]) analyses read. On the
//! sagged span the whole damper also moves axially with its clamp, as above.

use super::dofs::{DofMap, Fields};
use crate::banded::Scalar;
use crate::element::LOCAL;
use crate::mesh::Mesh;
use crate::model::Model;
use crate::sparse::SymCsc;

/// A point on the conductor, seen through the shape functions of its element.
#[derive(Debug, Clone, PartialEq)]
pub struct PointCoupling {
    /// Position (m).
    pub x_m: f64,
    /// Host element.
    pub element: usize,
    /// Local coordinate in the host element.
    pub xi: f64,
    /// Global DOF of each of the element's (w₁, θ₁, w₂, θ₂, b₁, b₂), `None` where a support
    /// holds it and for the cubic's absent bubbles.
    pub dofs: [Option<usize>; LOCAL],
    /// Shape-function values N(ξ) multiplying those DOFs.
    pub weights: [f64; LOCAL],
}

impl PointCoupling {
    /// The point at `x` (m) of the conductor meshed by `mesh` and numbered by `dofs`.
    pub fn at(mesh: &Mesh, dofs: &DofMap, x: f64) -> PointCoupling {
        Self::located(mesh, dofs, x, mesh.locate(x))
    }

    /// The point at `x` (m), already located: `(e, xi)` is [`Mesh::locate`] of `x`.
    pub fn located(mesh: &Mesh, dofs: &DofMap, x: f64, (e, xi): (usize, f64)) -> PointCoupling {
        PointCoupling {
            x_m: x,
            element: e,
            xi,
            dofs: dofs.local_dofs(e),
            weights: dofs.element.shape(xi, mesh.element_length(e)),
        }
    }

    /// The conductor displacement at this point for the DOF vector `u`.
    pub fn displacement<S: Scalar>(&self, u: &[S]) -> S {
        let mut w = S::zero();
        for (d, n) in self.dofs.iter().zip(self.weights) {
            if let Some(d) = d {
                w += u[*d] * S::from_real(n);
            }
        }
        w
    }

    /// Adds `scale · N` to the load vector `f` (a unit point force at this point, scaled).
    pub fn add_force<S: Scalar>(&self, f: &mut [S], scale: S) {
        for (d, n) in self.dofs.iter().zip(self.weights) {
            if let Some(d) = d {
                f[*d] += scale * S::from_real(n);
            }
        }
    }

    /// The lower-triangle entries (i ≥ j, global) of `s · N Nᵀ`: a point mass or spring of
    /// size `s` at this point, each pair of unknowns once.
    pub fn outer(&self, s: f64) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        (0..LOCAL).flat_map(move |a| {
            (0..=a).filter_map(move |b| match (self.dofs[a], self.dofs[b]) {
                // the bubbles are numbered before the element's right node
                (Some(i), Some(j)) => {
                    Some((i.max(j), i.min(j), s * self.weights[a] * self.weights[b]))
                }
                _ => None,
            })
        })
    }
}

/// [`Mesh::locate`] for points taken in ascending order: each point's element is found by
/// walking on from the last one's, not by a search from the start (a point on a node, or
/// left of the last one's element, is handed to [`Mesh::locate`], so ties go where it puts
/// them). The same `(e, ξ)` as [`Mesh::locate`] for every point, in any order; fast when
/// they ascend.
#[derive(Debug, Clone, Default)]
pub struct AscendingLocator {
    element: usize,
}

impl AscendingLocator {
    /// The element of `mesh` holding `x` (m) and the local coordinate there, as
    /// [`Mesh::locate`].
    pub fn locate(&mut self, mesh: &Mesh, x: f64) -> (usize, f64) {
        let e = &mut self.element;
        while *e + 1 < mesh.elements() && mesh.x[*e + 1] < x {
            *e += 1;
        }
        if mesh.x[*e + 1] == x || mesh.x[*e] >= x {
            let (found, xi) = mesh.locate(x);
            *e = found;
            return (found, xi);
        }
        (
            *e,
            ((x - mesh.x[*e]) / mesh.element_length(*e)).clamp(0.0, 1.0),
        )
    }
}

/// A Stockbridge damper's clamp: the conductor's displacement and slope there, each
/// through the host element's shape functions.
#[derive(Debug, Clone, PartialEq)]
pub struct ClampCoupling {
    /// The clamp point (displacement weights N(x)).
    pub point: PointCoupling,
    /// Slope weights N'(x) (1/m) on the same DOFs.
    pub slope_weights: [f64; LOCAL],
}

impl ClampCoupling {
    /// The clamp at `x` (m) of the conductor meshed by `mesh` and numbered by `dofs`.
    pub fn at(mesh: &Mesh, dofs: &DofMap, x: f64) -> ClampCoupling {
        let point = PointCoupling::at(mesh, dofs, x);
        let slope_weights = dofs
            .element
            .shape_dx(point.xi, mesh.element_length(point.element));
        ClampCoupling {
            point,
            slope_weights,
        }
    }

    /// The conductor's slope w'(x) at the clamp for the DOF vector `u`.
    pub fn slope<S: Scalar>(&self, u: &[S]) -> S {
        let mut t = S::zero();
        for (d, n) in self.point.dofs.iter().zip(self.slope_weights) {
            if let Some(d) = d {
                t += u[*d] * S::from_real(n);
            }
        }
        t
    }

    /// Arm `side`'s local unknowns (w_b, θ_b, w_t, θ_t) (0: towards −x, 1: towards +x) as
    /// combinations (global DOF, coefficient) of the global unknowns; `tips` are the
    /// damper's tip DOFs ([`DofMap::stockbridge`]).
    pub fn arm_map(&self, tips: &[Option<usize>; 4], side: usize) -> [Vec<(usize, f64)>; 4] {
        let dir = if side == 0 { -1.0 } else { 1.0 };
        let pc = &self.point;
        let on = |w: [f64; LOCAL]| -> Vec<(usize, f64)> {
            pc.dofs
                .iter()
                .zip(w)
                .filter_map(|(d, c)| d.map(|d| (d, c)))
                .collect()
        };
        let tip = |d: Option<usize>| d.map(|d| vec![(d, 1.0)]).unwrap_or_default();
        [
            on(pc.weights),
            on(self.slope_weights.map(|c| dir * c)),
            tip(tips[2 * side]),
            tip(tips[2 * side + 1]),
        ]
    }

    /// Arm `side`'s local unknowns (w_b, θ_b, w_t, θ_t) for the DOF vector `u`.
    pub fn arm_motion(&self, tips: &[Option<usize>; 4], side: usize, u: &[f64]) -> [f64; 4] {
        self.arm_map(tips, side)
            .map(|terms| terms.iter().map(|(d, c)| c * u[*d]).sum())
    }
}

/// Adds Tᵀ B T to `mat` for the arm block `blk` on the local unknowns mapped by `map`
/// ([`ClampCoupling::arm_map`]), lower triangle (global i ≥ j) added symmetrically.
pub fn add_arm_block(mat: &mut SymCsc, map: &[Vec<(usize, f64)>; 4], blk: &[[f64; 4]; 4]) {
    let mut g: Vec<((usize, usize), f64)> = Vec::new();
    for a in 0..4 {
        for b in 0..4 {
            if blk[a][b] == 0.0 {
                continue;
            }
            for (i, ci) in &map[a] {
                for (j, cj) in &map[b] {
                    if i >= j {
                        g.push(((*i, *j), ci * cj * blk[a][b]));
                    }
                }
            }
        }
    }
    for ((i, j), v) in g {
        mat.add_sym(i, j, v);
    }
}

/// The clamp couplings of every Stockbridge damper of `model`, in model order.
pub fn clamp_couplings(model: &Model, mesh: &Mesh, dofs: &DofMap) -> Vec<ClampCoupling> {
    model
        .stockbridges
        .iter()
        .map(|s| ClampCoupling::at(mesh, dofs, s.position_m))
        .collect()
}

/// The matrices of the Stockbridge dampers' messenger loss, on the system's pattern.
#[derive(Debug, Clone)]
pub struct MessengerLoss {
    /// Σ η Tᵀ K_a T over the arms: iη K_a is the hysteretic loss (N/m …).
    pub hysteretic: SymCsc,
    /// Σ Tᵀ C_a T: the equivalent viscous damping of the time domain (N s/m …).
    pub viscous: SymCsc,
}

/// Adds every Stockbridge damper's blocks (clamp mass, arms; see the module docs) to `k`
/// and `m`, and returns their loss matrices (`None` without dampers).
pub fn add_stockbridges(
    model: &Model,
    dofs: &DofMap,
    clamps: &[ClampCoupling],
    k: &mut SymCsc,
    m: &mut SymCsc,
) -> Option<MessengerLoss> {
    if model.stockbridges.is_empty() {
        return None;
    }
    let axial = dofs.fields() == Fields::Sagged;
    let mut hysteretic = SymCsc::zeros(k.pattern().clone());
    let mut viscous = SymCsc::zeros(k.pattern().clone());
    for ((sb, cc), tips) in model.stockbridges.iter().zip(clamps).zip(&dofs.stockbridge) {
        let d = &sb.damper;
        if d.clamp_mass_kg > 0.0 {
            for (i, j, v) in cc.point.outer(d.clamp_mass_kg) {
                m.add_sym(i, j, v);
            }
        }
        for (side, arm) in d.arms.iter().enumerate() {
            let map = cc.arm_map(tips, side);
            let am = arm.matrices();
            add_arm_block(k, &map, &am.stiffness);
            add_arm_block(m, &map, &am.mass);
            let loss = am.stiffness.map(|r| r.map(|v| arm.loss_factor * v));
            add_arm_block(&mut hysteretic, &map, &loss);
            add_arm_block(&mut viscous, &map, &arm.equivalent_damping());
        }
        if axial {
            let pc = &cc.point;
            let du = [dofs.u[pc.element], dofs.u[pc.element + 1]];
            let n = [1.0 - pc.xi, pc.xi];
            let s = d.mass_kg();
            for a in 0..2 {
                for b in 0..=a {
                    if let (Some(i), Some(j)) = (du[a], du[b]) {
                        m.add_sym(i, j, s * n[a] * n[b]);
                    }
                }
            }
        }
    }
    Some(MessengerLoss {
        hysteretic,
        viscous,
    })
}

/// The couplings of every attachment and every force of `model`, in model order.
pub fn couplings(
    model: &Model,
    mesh: &Mesh,
    dofs: &DofMap,
) -> (Vec<PointCoupling>, Vec<PointCoupling>) {
    let attachments = model
        .attachments
        .iter()
        .map(|a| PointCoupling::at(mesh, dofs, a.position_m))
        .collect();
    let forces = model
        .forces
        .iter()
        .map(|f| PointCoupling::at(mesh, dofs, f.position_m))
        .collect();
    (attachments, forces)
}

/// Adds every attachment's blocks (see the module docs) to stiffness `k`, mass `m` and
/// device damping `c`; `attachments` are the couplings in model order. On a sagged
/// numbering the devices' mass moves axially as well.
pub fn add_devices(
    model: &Model,
    dofs: &DofMap,
    attachments: &[PointCoupling],
    k: &mut SymCsc,
    m: &mut SymCsc,
    c: &mut SymCsc,
) {
    let axial = dofs.fields() == Fields::Sagged;
    for (a, (att, pc)) in model.attachments.iter().zip(attachments).enumerate() {
        let md = att.absorber.as_ref().map_or(0.0, |b| b.mass_kg);
        if att.mass_kg > 0.0 {
            for (i, j, v) in pc.outer(att.mass_kg) {
                m.add_sym(i, j, v);
            }
        }
        if axial && att.mass_kg + md > 0.0 {
            // u at the clamp: the element's axial field, bubbles included
            let d = dofs.axial_element_dofs(pc.element);
            let n = crate::frame::axial_field(dofs.element, pc.xi, 1.0).0;
            let s = att.mass_kg + md;
            for a in 0..5 {
                for b in 0..=a {
                    if let (Some(i), Some(j)) = (d[a], d[b]) {
                        m.add_sym(i, j, s * n[a] * n[b]);
                    }
                }
            }
        }
        if let (Some(abs), Some(y)) = (&att.absorber, dofs.absorber[a]) {
            for (mat, coef) in [(&mut *k, abs.stiffness_n_m), (&mut *c, abs.damping_n_s_m)] {
                for (i, j, v) in pc.outer(coef) {
                    mat.add_sym(i, j, v);
                }
                mat.add_sym(y, y, coef);
                for (d, n) in pc.dofs.iter().zip(pc.weights) {
                    if let Some(d) = d {
                        mat.add_sym(y, *d, -coef * n);
                    }
                }
            }
            m.add_sym(y, y, abs.mass_kg);
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::fe::discretise;
    use crate::mesh::Mesh;
    use crate::model::Model;

    /// The bench with a robot at 1.3 m, off the nodes of a uniform 10-element mesh.
    fn robot(extra: &str) -> Model {
        Model::from_toml_str(
            &format!(
                "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
                 diameter = 0.0144\nyoungs_modulus = 71e9\n\
                 [supports]\nleft = \"pinned\"\nright = \"clamped\"\n\
                 [[attachments]]\nposition = 1.3\nmass = 0.404\n\
                 absorber = {{ mass = 0.281, stiffness = 1000.0, damping = 0.1 }}\n{extra}"
            ),
            "t.toml",
        )
        .unwrap()
    }

    /// A deterministic, irregular vector.
    fn vector(n: usize) -> Vec<f64> {
        (0..n).map(|i| ((i * 7 + 3) as f64).sin()).collect()
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a / b - 1.0).abs()
    }

    #[test]
    fn the_ascending_locator_finds_what_locate_finds() {
        // a graded mesh, points on and between its nodes, at both supports and past them
        let mesh = Mesh::with_breakpoints(7.32, &[1.3, 1.31, 5.0], 9);
        let mut xs: Vec<f64> = mesh.x.clone();
        xs.extend((0..=400).map(|i| 7.32 * i as f64 / 400.0));
        xs.extend([-0.1, 8.0, 1.3 + 1e-15]);
        xs.sort_by(f64::total_cmp);
        // ascending, then in an order that steps back now and then
        let shuffled: Vec<f64> = (0..xs.len()).map(|i| xs[(i * 37) % xs.len()]).collect();
        for order in [&xs, &shuffled] {
            let mut walk = super::AscendingLocator::default();
            for &x in order {
                let (e, xi) = walk.locate(&mesh, x);
                let (e0, xi0) = mesh.locate(x);
                assert_eq!((e, xi.to_bits()), (e0, xi0.to_bits()), "x = {x}");
            }
        }
    }

    #[test]
    fn device_blocks_are_the_point_energies_through_the_shape_functions() {
        for extra in [
            "",
            "[gravity]\ng = 9.81\n[mesh]\nelement = \"cubic\"\n",
            "[gravity]\ng = 9.81\n[mesh]\nelement = \"quintic\"\n",
        ] {
            let m = robot(extra);
            let sys = discretise(&m, Mesh::uniform(7.32, 10)).unwrap();
            let v = vector(sys.len());
            let pc = &sys.attachments[0];
            assert!(pc.xi > 0.1 && pc.xi < 0.9, "off the nodes: {}", pc.xi);
            let w = pc.displacement(&v);
            let y = v[sys.dofs.absorber[0].unwrap()];
            // (M − M_c): the in-span mass under w(x), the absorber mass on y, and on the
            // sagged span the whole device moving axially with its clamp
            let mut kinetic = 0.404 * w * w + 0.281 * y * y;
            if !sys.dofs.u.is_empty() {
                // u(ξ) of the element's axial field: quadratic on the cubic frame element,
                // (1 − ξ)u₁ + ξu₂ + 4ξ(1 − ξ)α, quartic on the quintic
                let at = |d: Option<usize>| d.map_or(0.0, |d| v[d]);
                let d = sys.dofs.axial_element_dofs(pc.element);
                let u: f64 = match sys.dofs.element {
                    crate::element::Kind::Cubic => {
                        let (a, b, alpha) = (at(d[0]), at(d[1]), at(d[2]));
                        (1.0 - pc.xi) * a + pc.xi * b + 4.0 * pc.xi * (1.0 - pc.xi) * alpha
                    }
                    crate::element::Kind::Quintic => crate::frame::quintic::axial_shape(pc.xi)
                        .iter()
                        .zip(d)
                        .map(|(n, d)| n * at(d))
                        .sum(),
                };
                kinetic += (0.404 + 0.281) * u * u;
            }
            let dm = sys.m.bilinear(&v, &v) - sys.m_conductor.bilinear(&v, &v);
            assert!(rel(dm, kinetic) < 1e-12, "{extra}: {dm} vs {kinetic}");
            // (K − K_c) and C: the spring and dashpot on the stroke y − w(x)
            let stroke = y - w;
            // a difference of two forms of size vᵀKv keeps their round-off, ε vᵀKv (the
            // sagged span's axial stiffness makes them 10⁷ times the spring's energy)
            let dk = sys.k.bilinear(&v, &v) - sys.k_conductor.bilinear(&v, &v);
            let spring = 1000.0 * stroke * stroke;
            let round_off = 64.0 * f64::EPSILON * sys.k.bilinear(&v, &v) / spring;
            assert!(
                rel(dk, spring) < 1e-12 + round_off,
                "{extra}: {dk} vs {spring}"
            );
            let c = sys.c_devices.bilinear(&v, &v);
            assert!(rel(c, 0.1 * stroke * stroke) < 1e-12, "{extra}: {c}");
        }
    }
}
