//! The discretised span: mesh, numbering, couplings and the global matrices K, M and C,
//! all on one sparse pattern.

use super::coupling::{ClampCoupling, MessengerLoss, PointCoupling};
use super::dofs::DofMap;
use super::scatter;
use crate::element;
use crate::frame;
use crate::mesh::Mesh;
use crate::sparse::SymCsc;
use std::sync::Arc;

/// The discretised span: mesh, numbering and the global matrices, all sharing one pattern.
#[derive(Debug, Clone)]
pub struct System {
    /// The mesh.
    pub mesh: Mesh,
    /// The numbering.
    pub dofs: DofMap,
    /// Stiffness (N/m …): bending, tension and absorber springs (on the sagged span, the
    /// tangent about the static state).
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
    /// Tension T the conductor was assembled with (N); the horizontal tension H at the
    /// supports of a sagged span.
    pub tension_n: f64,
    /// Spring stiffness of each attachment's absorber (N/m), in model order.
    pub absorber_stiffness: Vec<Option<f64>>,
    /// The two arms of each Stockbridge damper, in model order (towards −x, towards +x).
    pub stockbridge_arms: Vec<[crate::aeolian::impedance::Arm; 2]>,
    /// Coupling of each attachment to the conductor, in model order.
    pub attachments: Vec<PointCoupling>,
    /// Coupling of each Stockbridge damper's clamp to the conductor, in model order (its
    /// clamp mass and arms are in K and M; the tips are [`DofMap::stockbridge`]).
    pub stockbridges: Vec<ClampCoupling>,
    /// The Stockbridge dampers' messenger loss (hysteretic and equivalent viscous), `None`
    /// without dampers; neither is in [`System::c_devices`].
    pub messenger_loss: Option<MessengerLoss>,
    /// Coupling of each force to the conductor, in model order.
    pub forces: Vec<PointCoupling>,
    /// The static state a sagged system is linearised about (`None` for the taut span);
    /// it gives [`System::stiffness_energy`] the tangent's energy.
    pub prestress: Option<Arc<Prestress>>,
    /// Whether M couples no axial unknown to any other unknown (so on every system
    /// assembled here: the conductor's mass and a device's act on u and w apart), so that
    /// a mode's axial kinetic energy φ_uᵀMφ_u is read off Mφ at the axial unknowns
    /// ([`System::axial_energy_fraction_from`]).
    pub axial_mass_decoupled: bool,
}

/// The quintic shape functions' derivatives at the Gauss points of every element of one
/// mesh: what [`System::stiffness_energy`] weighs a mode's local values with. They depend
/// on the element lengths alone, and a modal solve asks the energy of every mode it finds
/// on one system, so each thread keeps the tables of the last mesh it saw.
#[derive(Debug)]
struct QuinticTables {
    /// The mesh's node positions (m): the key.
    x: Vec<f64>,
    /// Four-point Gauss points and weights on [0, 1] (curvature).
    g4: [(f64, f64); 4],
    /// Five-point Gauss points and weights on [0, 1] (slope).
    g5: [(f64, f64); 5],
    /// Per element, d²N/dx² at each point of `g4` (1/m², 1/m).
    dxx: Vec<[[f64; element::LOCAL]; 4]>,
    /// Per element, dN/dx at each point of `g5` (1/m, 1).
    dx: Vec<[[f64; element::LOCAL]; 5]>,
}

thread_local! {
    static QUINTIC_TABLES: std::cell::RefCell<Option<std::rc::Rc<QuinticTables>>> =
        const { std::cell::RefCell::new(None) };
}

impl QuinticTables {
    /// The tables of `sys`'s mesh (quintic elements): this thread's last, when they are of
    /// the same node positions (bit for bit), or new ones.
    fn of(sys: &System) -> std::rc::Rc<QuinticTables> {
        let x = &sys.mesh.x;
        if let Some(t) = QUINTIC_TABLES.with_borrow(|t| {
            t.as_ref()
                .filter(|t| {
                    t.x.len() == x.len()
                        && t.x.iter().zip(x).all(|(a, b)| a.to_bits() == b.to_bits())
                })
                .cloned()
        }) {
            return t;
        }
        let kind = element::Kind::Quintic;
        let (g4, g5) = (crate::frame::gauss4(), element::gauss5());
        let lengths = (0..sys.mesh.elements()).map(|e| sys.mesh.element_length(e));
        let (dxx, dx) = lengths
            .map(|h| {
                (
                    g4.map(|(xi, _)| kind.shape_dxx(xi, h)),
                    g5.map(|(xi, _)| kind.shape_dx(xi, h)),
                )
            })
            .unzip();
        let t = std::rc::Rc::new(QuinticTables {
            x: x.clone(),
            g4,
            g5,
            dxx,
            dx,
        });
        QUINTIC_TABLES.with_borrow_mut(|slot| *slot = Some(t.clone()));
        t
    }
}

/// What the sagged system's stiffness energy needs: every element's linearisation about
/// the static state.
#[derive(Debug, Clone, PartialEq)]
pub struct Prestress {
    /// The tangent data of every cubic frame element ([`frame`]); empty on quintic ones.
    pub elements: Vec<frame::Linearisation>,
    /// The tangent data of every quintic frame element ([`frame::quintic`]); empty on
    /// cubic ones.
    pub quintic: Vec<frame::quintic::Linearisation>,
    /// Section with the static stretch ratio.
    pub section: frame::Section,
    /// Mass per reference length the elements' mass was formed with (kg/m).
    pub mass_per_reference_length_kg_m: f64,
}

impl Prestress {
    /// EA/ρ (N) of element `e`: the axial stiffness per unit of reference strain.
    pub fn axial_stiffness_n(&self, e: usize) -> f64 {
        match self.elements.get(e) {
            Some(lin) => lin.axial_stiffness_n,
            None => self.quintic[e].axial_stiffness_n,
        }
    }

    /// The static state's unit tangent (t_x, t_y) of element `e` near its left (`left`) or
    /// right end (at the Gauss point nearest it).
    pub fn end_tangent(&self, e: usize, left: bool) -> (f64, f64) {
        match self.elements.get(e) {
            Some(lin) => lin.end_tangent(left),
            None => self.quintic[e].end_tangent(left),
        }
    }

    /// The static turning rate (1/m) at element `e`'s left (`left`) or right end: the
    /// cubic element's at its Gauss point nearest that end, the quintic's at the node.
    pub fn end_turning_rate(&self, e: usize, left: bool) -> f64 {
        match self.elements.get(e) {
            Some(lin) => lin.end_turning_rate(left),
            None => self.quintic[e].end_turning_rate(left),
        }
    }
}

impl System {
    /// The stiffness energy uᵀKu (J for u in m, ×2), summed element by element from
    /// curvatures and slopes rather than from K's entries.
    ///
    /// K's bending entries are ~EI/h³ and cancel for a smooth u, so uᵀKu formed from them
    /// loses digits as (kh)⁻⁴; in curvature form, EI h/3 (κ₁² + κ₁κ₂ + κ₂²) with
    /// κ₁,₂ = ∓(6Δw/h − (4,2)θ₁ − (2,4)θ₂)/h, only a first difference remains. The
    /// tension part ∫T w'² uses three-point Gauss, exact for the quartic integrand. On a
    /// sagged system each element's tangent energy comes from its linearisation
    /// ([`frame::Linearisation::energy`]), in the same cancellation-free spirit.
    pub fn stiffness_energy(&self, u: &[f64]) -> f64 {
        let mut e = match &self.prestress {
            Some(p) => self.sagged_energy(p, u),
            None => self.taut_energy(u),
        };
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
        e + self.stockbridge_energy(u)
    }

    /// The Stockbridge arms' part of uᵀKu: Σ qᵀ K_a q over the arms' local unknowns q.
    pub fn stockbridge_energy(&self, u: &[f64]) -> f64 {
        let mut e = 0.0;
        for ((cc, tips), arms) in self
            .stockbridges
            .iter()
            .zip(&self.dofs.stockbridge)
            .zip(&self.stockbridge_arms)
        {
            for (side, arm) in arms.iter().enumerate() {
                let q = cc.arm_motion(tips, side, u);
                let k = arm.matrices().stiffness;
                for a in 0..4 {
                    for b in 0..4 {
                        e += q[a] * k[a][b] * q[b];
                    }
                }
            }
        }
        e
    }

    fn sagged_energy(&self, p: &Prestress, v: &[f64]) -> f64 {
        let at = |d: Option<usize>| d.map_or(0.0, |d| v[d]);
        let mut e = 0.0;
        for (el, lin) in p.elements.iter().enumerate() {
            let dq = self.dofs.frame_dofs(el).map(at);
            e += match self.dofs.bubble.get(el).and_then(|b| b[0]) {
                Some(b) => lin.energy_with_bubble(&dq, v[b]),
                None => lin.energy(&dq),
            };
        }
        for (el, lin) in p.quintic.iter().enumerate() {
            e += lin.energy(&self.dofs.frame_dofs_quintic(el).map(at));
        }
        e
    }

    fn taut_energy(&self, u: &[f64]) -> f64 {
        if self.dofs.element == element::Kind::Quintic {
            return self.quintic_energy(u);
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
        e
    }

    /// [`System::taut_energy`] on quintic elements: the cubic curvature squared by
    /// four-point Gauss (exact for degree 7) and the quartic slope squared by five-point
    /// Gauss (degree 9), each from the element's own derivatives of its local values.
    fn quintic_energy(&self, u: &[f64]) -> f64 {
        let dot = |a: &[f64; element::LOCAL], b: &[f64; element::LOCAL]| -> f64 {
            a.iter().zip(b).map(|(x, y)| x * y).sum()
        };
        let tables = QuinticTables::of(self);
        let mut e = 0.0;
        for el in 0..self.mesh.elements() {
            let h = self.mesh.element_length(el);
            let v = self.local_values(u, el);
            if self.ei_nm2 != 0.0 {
                let s: f64 = tables.dxx[el]
                    .iter()
                    .zip(&tables.g4)
                    .map(|(n, &(_, wt))| wt * dot(n, &v).powi(2))
                    .sum();
                e += self.ei_nm2 * h * s;
            }
            if self.tension_n != 0.0 {
                let s: f64 = tables.dx[el]
                    .iter()
                    .zip(&tables.g5)
                    .map(|(n, &(_, wt))| wt * dot(n, &v).powi(2))
                    .sum();
                e += self.tension_n * h * s;
            }
        }
        e
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.dofs.len
    }

    /// True for a system with no unknowns (never produced by [`super::discretise()`]).
    pub fn is_empty(&self) -> bool {
        self.dofs.len == 0
    }

    /// The point of the conductor at `x` (m), through its element's shape functions.
    pub fn coupling_at(&self, x: f64) -> PointCoupling {
        PointCoupling::at(&self.mesh, &self.dofs, x)
    }

    /// Conductor displacement w(x) (m) for the DOF vector `u`, from the element shape
    /// functions.
    pub fn displacement_at<S: crate::banded::Scalar>(&self, u: &[S], x: f64) -> S {
        self.coupling_at(x).displacement(u)
    }

    /// Nodal (w, θ) of element `e` for the DOF vector `u` (zeros where held). On quintic
    /// elements these do not determine the field inside: read it through
    /// [`System::local_values`] and the element's functions ([`System::field_at`]).
    pub fn element_values(&self, u: &[f64], e: usize) -> [f64; 4] {
        self.dofs.element_dofs(e).map(|d| d.map_or(0.0, |d| u[d]))
    }

    /// Element `e`'s local values (w₁, θ₁, w₂, θ₂, b₁, b₂) for the DOF vector `u` (zeros
    /// where held, and the cubic's absent bubbles), the order of [`element::Kind::shape`].
    pub fn local_values(&self, u: &[f64], e: usize) -> [f64; element::LOCAL] {
        self.dofs.local_dofs(e).map(|d| d.map_or(0.0, |d| u[d]))
    }

    /// (w, w′, w″) (m, rad, 1/m) at local coordinate `xi` of element `e` for the DOF vector
    /// `u`, through the element's own shape functions.
    pub fn field_at(&self, u: &[f64], e: usize, xi: f64) -> (f64, f64, f64) {
        let kind = self.dofs.element;
        let h = self.mesh.element_length(e);
        let v = self.local_values(u, e);
        let dot = |n: [f64; element::LOCAL]| -> f64 { n.iter().zip(&v).map(|(a, b)| a * b).sum() };
        (
            dot(kind.shape(xi, h)),
            dot(kind.shape_dx(xi, h)),
            dot(kind.shape_dxx(xi, h)),
        )
    }

    /// The bending stiffness K_b of the conductor alone (N/m …) on the transverse unknowns,
    /// for a loss factor on EI.
    pub fn bending_stiffness(&self) -> SymCsc {
        let mut kb = SymCsc::zeros(self.k.pattern().clone());
        for e in 0..self.mesh.elements() {
            let h = self.mesh.element_length(e);
            match self.dofs.element {
                element::Kind::Cubic => {
                    let blk = element::bending_stiffness(h, self.ei_nm2);
                    scatter::add_block(&mut kb, &self.dofs.element_dofs(e), &blk);
                }
                kind => {
                    let blk = kind.bending_stiffness(h, self.ei_nm2);
                    scatter::add_block(&mut kb, &self.dofs.local_dofs(e), &blk);
                }
            }
        }
        kb
    }

    /// [`System::axial_energy_fraction`] from `m_phi` = M φ already formed: with the axial
    /// mass decoupled ([`System::axial_mass_decoupled`]) φ_uᵀMφ_u is the sum of φ (Mφ) over
    /// the axial unknowns, one pass over them instead of one over M.
    pub fn axial_energy_fraction_from(&self, phi: &[f64], m_phi: &[f64]) -> Option<f64> {
        if !self.axial_mass_decoupled {
            return self.axial_energy_fraction(phi);
        }
        if self.dofs.u.iter().all(|d| d.is_none()) {
            return None;
        }
        let total: f64 = phi.iter().zip(m_phi).map(|(a, b)| a * b).sum();
        let axial: f64 = self.dofs.axial_dofs().map(|d| phi[d] * m_phi[d]).sum();
        (total > 0.0).then(|| axial / total)
    }

    /// Whether the mass `m` on the numbering `dofs` couples no axial unknown to another
    /// kind of unknown (see [`System::axial_mass_decoupled`]).
    pub fn axial_mass_is_decoupled(dofs: &DofMap, m: &SymCsc) -> bool {
        let mut axial = vec![false; dofs.len];
        for d in dofs.axial_dofs() {
            axial[d] = true;
        }
        let (p, values) = (m.pattern(), m.values());
        let (cp, ri) = (p.col_ptr(), p.row_idx());
        (0..dofs.len)
            .all(|j| (cp[j]..cp[j + 1]).all(|k| axial[ri[k]] == axial[j] || values[k] == 0.0))
    }

    /// Share of a mode's kinetic energy in axial motion, (φ_uᵀ M φ_u)/(φᵀ M φ), for a
    /// sagged system; `None` for a taut one (no axial unknowns).
    pub fn axial_energy_fraction(&self, phi: &[f64]) -> Option<f64> {
        if self.dofs.u.iter().all(|d| d.is_none()) {
            return None;
        }
        let mut pu = vec![0.0; phi.len()];
        for d in self.dofs.axial_dofs() {
            pu[d] = phi[d];
        }
        // both quadratic forms in one pass over M
        let (p, values) = (self.m.pattern(), self.m.values());
        let (cp, ri) = (p.col_ptr(), p.row_idx());
        let (mut total, mut axial) = (0.0, 0.0);
        for j in 0..phi.len() {
            let (mut t, mut a) = (0.0, 0.0);
            for k in cp[j]..cp[j + 1] {
                let i = ri[k];
                t += values[k] * phi[i];
                a += values[k] * pu[i];
            }
            total += t * phi[j];
            axial += a * pu[j];
        }
        (total > 0.0).then(|| axial / total)
    }
}

#[cfg(test)]
mod tests {
    use crate::element::{self, Kind};
    use crate::fe::discretise;
    use crate::mesh::Mesh;
    use crate::model::Model;

    fn quintic_bench() -> Model {
        Model::from_toml_str(
            "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
             diameter = 0.0144\nyoungs_modulus = 71e9\n\
             [supports]\nleft = \"pinned\"\nright = \"clamped\"\n\
             [mesh]\nelement = \"quintic\"\n",
            "t.toml",
        )
        .unwrap()
    }

    /// The quintic energy formed with the shape functions evaluated afresh for every
    /// element, as the tables hold them.
    fn untabulated(sys: &super::System, u: &[f64]) -> f64 {
        let dot = |a: [f64; element::LOCAL], b: &[f64; element::LOCAL]| -> f64 {
            a.iter().zip(b).map(|(x, y)| x * y).sum()
        };
        let mut e = 0.0;
        for el in 0..sys.mesh.elements() {
            let h = sys.mesh.element_length(el);
            let v = sys.local_values(u, el);
            let s: f64 = crate::frame::gauss4()
                .iter()
                .map(|&(xi, wt)| wt * dot(Kind::Quintic.shape_dxx(xi, h), &v).powi(2))
                .sum();
            e += sys.ei_nm2 * h * s;
            let s: f64 = element::gauss5()
                .iter()
                .map(|&(xi, wt)| wt * dot(Kind::Quintic.shape_dx(xi, h), &v).powi(2))
                .sum();
            e += sys.tension_n * h * s;
        }
        e
    }

    #[test]
    fn tabulated_quintic_energy_is_the_untabulated_one_on_every_mesh() {
        let m = quintic_bench();
        let meshes = [
            Mesh::uniform(7.32, 9),
            Mesh::with_breakpoints(7.32, &[1.3, 5.5], 11),
            Mesh::uniform(7.32, 9),
        ];
        for mesh in meshes {
            let sys = discretise(&m, mesh).unwrap();
            for seed in 0..3 {
                let u: Vec<f64> = (0..sys.len())
                    .map(|i| ((i * 7 + 3 + seed) as f64).sin())
                    .collect();
                let e = sys.stiffness_energy(&u);
                assert_eq!(e.to_bits(), untabulated(&sys, &u).to_bits());
                // and it is uᵀKu (the quadratures are exact for the element's polynomials)
                let form = sys.k.bilinear(&u, &u);
                assert!((e / form - 1.0).abs() < 1e-9, "{e} vs {form}");
            }
        }
    }

    /// The axial share read off Mφ is the one summed over M, on a sagged span with a mass,
    /// an absorber and (cubic) a Stockbridge damper, on both elements; a taut span has none.
    #[test]
    fn the_axial_share_from_m_phi_is_the_one_over_m() {
        let devices = "[gravity]\ng = 9.81\n\
             [[attachments]]\nposition = 2.1\nmass = 0.4\n\
             absorber = { mass = 0.2, stiffness = 900.0 }\n";
        let damper = "[[attachments]]\nposition = 5.3\nstockbridge = { clamp_mass = 0.35, arms = [\
             { length = 0.157, messenger_flexural_rigidity = 4.9, loss_factor = 0.1, \
             messenger_mass_per_length = 0.77, mass = 0.86, rotary_inertia = 1.8e-3, cg_offset = 0.02 },\
             { length = 0.113, messenger_flexural_rigidity = 4.9, loss_factor = 0.1, \
             messenger_mass_per_length = 0.77, mass = 0.77, rotary_inertia = 9.6e-4, cg_offset = 0.01 },\
             ] }\n";
        // (the quintic takes no Stockbridge damper)
        for (element, damper) in [("cubic", damper), ("quintic", "")] {
            let text = format!(
                "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
                 diameter = 0.0144\nyoungs_modulus = 71e9\n\
                 [supports]\nleft = \"pinned\"\nright = \"clamped\"\n\
                 [mesh]\nelement = \"{element}\"\n{devices}{damper}"
            );
            let m = Model::from_toml_str(&text, "t.toml").unwrap();
            let sys = discretise(&m, Mesh::with_breakpoints(7.32, &[2.1, 5.3], 12)).unwrap();
            assert!(sys.axial_mass_decoupled, "{element}");
            let phi: Vec<f64> = (0..sys.len()).map(|i| ((i * 5 + 1) as f64).cos()).collect();
            let mut m_phi = vec![0.0; sys.len()];
            sys.m.mul_vec(&phi, &mut m_phi);
            let (fast, full) = (
                sys.axial_energy_fraction_from(&phi, &m_phi).unwrap(),
                sys.axial_energy_fraction(&phi).unwrap(),
            );
            assert!(
                fast > 0.01 && (fast - full).abs() < 1e-14,
                "{element}: {fast} vs {full}"
            );
        }
        let taut = discretise(&quintic_bench(), Mesh::uniform(7.32, 9)).unwrap();
        let phi = vec![1.0; taut.len()];
        assert_eq!(taut.axial_energy_fraction_from(&phi, &phi), None);
    }
}
