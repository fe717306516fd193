//! Degrees of freedom, boundary conditions and the sparse global matrices K, M and C.
//!
//! Numbering runs node by node from the left support: (w, θ) of each node, minus the ones
//! the supports hold (w at a pinned end, w and θ at a clamped end), and right after a node
//! the vertical displacement y of every absorber whose host element starts there. This
//! order keeps the matrices banded.
//!
//! A device at x couples through the element's shape functions N(x), so that the
//! conductor's displacement under it is w(x) = N(x)·u_e; it need not sit on a node:
//!
//! ```text
//! in-span mass m_i:            M_ee += m_i N Nᵀ
//! absorber spring k (and c):   K += k [N Nᵀ  −N; −Nᵀ  1]   on (u_e, y)
//! absorber mass m_d:           M_yy += m_d
//! ```

use crate::element;
use crate::mesh::Mesh;
use crate::model::{Model, Support};
use crate::sparse::{Pattern, SymCsc};
use std::sync::Arc;

/// A point on the conductor, seen through the shape functions of its element.
#[derive(Debug, Clone, PartialEq)]
pub struct PointCoupling {
    /// Position (m).
    pub x_m: f64,
    /// Host element.
    pub element: usize,
    /// Local coordinate in the host element.
    pub xi: f64,
    /// Global DOF of each of the element's (w₁, θ₁, w₂, θ₂), `None` where a support holds it.
    pub dofs: [Option<usize>; 4],
    /// Shape-function values N(ξ) multiplying those DOFs.
    pub weights: [f64; 4],
}

impl PointCoupling {
    /// The conductor displacement at this point for the DOF vector `u`.
    pub fn displacement<S: crate::banded::Scalar>(&self, u: &[S]) -> S {
        let mut w = S::zero();
        for (d, n) in self.dofs.iter().zip(self.weights) {
            if let Some(d) = d {
                w += u[*d] * S::from_real(n);
            }
        }
        w
    }

    /// Adds `scale · N` to the load vector `f` (a unit point force at this point, scaled).
    pub fn add_force<S: crate::banded::Scalar>(&self, f: &mut [S], scale: S) {
        for (d, n) in self.dofs.iter().zip(self.weights) {
            if let Some(d) = d {
                f[*d] += scale * S::from_real(n);
            }
        }
    }
}

/// Where each unknown lives in the global vector.
#[derive(Debug, Clone, PartialEq)]
pub struct DofMap {
    /// Number of unknowns.
    pub len: usize,
    /// Global index of w at each node (`None` where held).
    pub w: Vec<Option<usize>>,
    /// Global index of θ at each node (`None` where held).
    pub theta: Vec<Option<usize>>,
    /// Global index of each attachment's absorber displacement (`None` without absorber),
    /// in model order.
    pub absorber: Vec<Option<usize>>,
    /// Global index of the axial displacement u at each node (`None` where held); empty
    /// for the taut span, which has no axial unknowns (see [`crate::statics`]).
    pub u: Vec<Option<usize>>,
}

impl DofMap {
    /// The global DOFs of element `e`'s (w₁, θ₁, w₂, θ₂).
    pub fn element_dofs(&self, e: usize) -> [Option<usize>; 4] {
        [self.w[e], self.theta[e], self.w[e + 1], self.theta[e + 1]]
    }

    /// Number of conductor unknowns (excluding absorbers).
    pub fn conductor_len(&self) -> usize {
        self.len - self.absorber.iter().flatten().count()
    }
}

/// The discretised span: mesh, numbering and the global matrices, all sharing one pattern.
#[derive(Debug, Clone)]
pub struct System {
    /// The mesh.
    pub mesh: Mesh,
    /// The numbering.
    pub dofs: DofMap,
    /// Stiffness (N/m …): bending, tension and absorber springs.
    pub k: SymCsc,
    /// Mass (kg …): consistent conductor mass, in-span masses, absorber masses.
    pub m: SymCsc,
    /// Discrete viscous damping of the absorber dashpots (N s/m).
    pub c_devices: SymCsc,
    /// Stiffness of the conductor alone (bending and tension, no absorber springs), for
    /// the conductor's own damping (N/m …).
    pub k_conductor: SymCsc,
    /// Consistent mass of the conductor alone (no in-span or absorber masses), for the
    /// conductor's own damping (kg …).
    pub m_conductor: SymCsc,
    /// Bending rigidity EI the conductor was assembled with (N m²).
    pub ei_nm2: f64,
    /// Tension T the conductor was assembled with (N).
    pub tension_n: f64,
    /// Spring stiffness of each attachment's absorber (N/m), in model order.
    pub absorber_stiffness: Vec<Option<f64>>,
    /// Coupling of each attachment to the conductor, in model order.
    pub attachments: Vec<PointCoupling>,
    /// Coupling of each force to the conductor, in model order.
    pub forces: Vec<PointCoupling>,
    /// The static state a sagged system is linearised about (`None` for the taut span);
    /// it gives [`System::stiffness_energy`] the tangent's energy.
    pub prestress: Option<Arc<crate::statics::Prestress>>,
}

impl System {
    /// Assembles the taut-span matrices of `model` on `mesh`.
    pub fn assemble(model: &Model, mesh: Mesh) -> System {
        let c = &model.conductor;
        let nodes = mesh.x.len();
        let last = nodes - 1;
        let host: Vec<usize> = model
            .attachments
            .iter()
            .map(|a| mesh.locate(a.position_m).0)
            .collect();

        // numbering
        let mut next = 0usize;
        let mut take = || {
            next += 1;
            next - 1
        };
        let mut w = vec![None; nodes];
        let mut theta = vec![None; nodes];
        let mut absorber = vec![None; model.attachments.len()];
        for i in 0..nodes {
            let end = if i == 0 {
                Some(model.left)
            } else if i == last {
                Some(model.right)
            } else {
                None
            };
            if end.is_none() {
                w[i] = Some(take());
            }
            if end != Some(Support::Clamped) {
                theta[i] = Some(take());
            }
            for (a, att) in model.attachments.iter().enumerate() {
                if att.absorber.is_some() && host[a] == i.min(last - 1) && i < last {
                    absorber[a] = Some(take());
                }
            }
        }
        let dofs = DofMap {
            len: next,
            w,
            theta,
            absorber,
            u: Vec::new(),
        };

        let couple = |x: f64| -> PointCoupling {
            let (e, xi) = mesh.locate(x);
            PointCoupling {
                x_m: x,
                element: e,
                xi,
                dofs: dofs.element_dofs(e),
                weights: element::shape(xi, mesh.element_length(e)),
            }
        };
        let attachments: Vec<PointCoupling> = model
            .attachments
            .iter()
            .map(|a| couple(a.position_m))
            .collect();
        let forces: Vec<PointCoupling> =
            model.forces.iter().map(|f| couple(f.position_m)).collect();

        // structure: every element block, and each absorber with its host element
        let mut pairs = Vec::new();
        for e in 0..mesh.elements() {
            let d = dofs.element_dofs(e);
            for a in d.iter().flatten() {
                for b in d.iter().flatten() {
                    pairs.push((*a, *b));
                }
            }
        }
        for (a, pc) in attachments.iter().enumerate() {
            if let Some(y) = dofs.absorber[a] {
                pairs.push((y, y));
                for d in pc.dofs.iter().flatten() {
                    pairs.push((y, *d));
                }
            }
        }
        let pattern = Arc::new(Pattern::from_pairs(dofs.len, pairs));
        let mut k = SymCsc::zeros(pattern.clone());
        let mut m = SymCsc::zeros(pattern.clone());
        let mut cd = SymCsc::zeros(pattern);

        let add_block = |mat: &mut SymCsc, d: &[Option<usize>; 4], blk: &element::Matrix4| {
            for a in 0..4 {
                for b in 0..=a {
                    if let (Some(i), Some(j)) = (d[a], d[b]) {
                        mat.add_sym(i, j, blk[a][b]);
                    }
                }
            }
        };
        for e in 0..mesh.elements() {
            let h = mesh.element_length(e);
            let d = dofs.element_dofs(e);
            add_block(
                &mut k,
                &d,
                &element::stiffness(h, c.flexural_rigidity_nm2, c.tension_n),
            );
            add_block(&mut m, &d, &element::mass(h, c.mass_per_length_kg_m));
        }
        let (k_conductor, m_conductor) = (k.clone(), m.clone());
        let outer = |n: &[f64; 4], s: f64| -> element::Matrix4 {
            let mut o = [[0.0; 4]; 4];
            for a in 0..4 {
                for b in 0..4 {
                    o[a][b] = s * n[a] * n[b];
                }
            }
            o
        };
        for (a, (att, pc)) in model.attachments.iter().zip(&attachments).enumerate() {
            if att.mass_kg > 0.0 {
                add_block(&mut m, &pc.dofs, &outer(&pc.weights, att.mass_kg));
            }
            if let (Some(abs), Some(y)) = (&att.absorber, dofs.absorber[a]) {
                for (mat, coef) in [(&mut k, abs.stiffness_n_m), (&mut cd, abs.damping_n_s_m)] {
                    add_block(mat, &pc.dofs, &outer(&pc.weights, coef));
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
        System {
            mesh,
            dofs,
            k,
            m,
            c_devices: cd,
            k_conductor,
            m_conductor,
            ei_nm2: c.flexural_rigidity_nm2,
            tension_n: c.tension_n,
            absorber_stiffness: model
                .attachments
                .iter()
                .map(|a| a.absorber.as_ref().map(|b| b.stiffness_n_m))
                .collect(),
            attachments,
            forces,
            prestress: None,
        }
    }

    /// The stiffness energy uᵀKu (J for u in m, ×2), summed element by element from
    /// curvatures and slopes rather than from K's entries.
    ///
    /// K's bending entries are ~EI/h³ and cancel for a smooth u, so uᵀKu formed from them
    /// loses digits as (kh)⁻⁴; in curvature form, EI h/3 (κ₁² + κ₁κ₂ + κ₂²) with
    /// κ₁,₂ = ∓(6Δw/h − (4,2)θ₁ − (2,4)θ₂)/h, only a first difference remains. The
    /// tension part ∫T w'² uses three-point Gauss, exact for the quartic integrand.
    pub fn stiffness_energy(&self, u: &[f64]) -> f64 {
        if let Some(p) = &self.prestress {
            return p.stiffness_energy(self, u);
        }
        // 3-point Gauss on [0, 1] (exact for the quartic (w')²): per point, the weight and
        // the slope's coefficients on the chord (w2 − w1)/h, θ1 and θ2
        let g = [0.5 - 0.5 * 0.6f64.sqrt(), 0.5, 0.5 + 0.5 * 0.6f64.sqrt()].map(|xi: f64| {
            let x2 = xi * xi;
            let wt = if xi == 0.5 { 8.0 / 18.0 } else { 5.0 / 18.0 };
            (
                wt,
                6.0 * (xi - x2),
                1.0 - 4.0 * xi + 3.0 * x2,
                3.0 * x2 - 2.0 * xi,
            )
        });
        let mut e = 0.0;
        for el in 0..self.mesh.elements() {
            let h = self.mesh.element_length(el);
            let [w1, t1, w2, t2] = self.element_values(u, el);
            let chord = (w2 - w1) / h;
            let k1 = (6.0 * chord - 4.0 * t1 - 2.0 * t2) / h;
            let k2 = (-6.0 * chord + 2.0 * t1 + 4.0 * t2) / h;
            e += self.ei_nm2 * h / 3.0 * (k1 * k1 + k1 * k2 + k2 * k2);
            if self.tension_n != 0.0 {
                let mut s = 0.0;
                for (wt, cc, c1, c2) in g {
                    let slope = cc * chord + c1 * t1 + c2 * t2;
                    s += wt * slope * slope;
                }
                e += self.tension_n * h * s;
            }
        }
        for ((pc, y), k) in self
            .attachments
            .iter()
            .zip(&self.dofs.absorber)
            .zip(&self.absorber_stiffness)
        {
            if let (Some(y), Some(k)) = (y, k) {
                let stretch = u[*y] - pc.displacement(u);
                e += k * stretch * stretch;
            }
        }
        e
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.dofs.len
    }

    /// True for a system with no unknowns (never produced by [`System::assemble`]).
    pub fn is_empty(&self) -> bool {
        self.dofs.len == 0
    }

    /// Conductor displacement w(x) (m) for the DOF vector `u`, from the element shape
    /// functions.
    pub fn displacement_at<S: crate::banded::Scalar>(&self, u: &[S], x: f64) -> S {
        let (e, xi) = self.mesh.locate(x);
        let n = element::shape(xi, self.mesh.element_length(e));
        let mut w = S::zero();
        for (d, n) in self.dofs.element_dofs(e).iter().zip(n) {
            if let Some(d) = d {
                w += u[*d] * S::from_real(n);
            }
        }
        w
    }

    /// Nodal (w, θ) of element `e` for the DOF vector `u` (zeros where held).
    pub fn element_values(&self, u: &[f64], e: usize) -> [f64; 4] {
        self.dofs.element_dofs(e).map(|d| d.map_or(0.0, |d| u[d]))
    }
}
