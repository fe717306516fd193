//! The one numbering of the unknowns, driven by the fields each node carries.
//!
//! Unknowns run node by node from the left support: the node's fields ((w, θ) on the taut
//! span, (u, w, θ) on the sagged one) minus the ones its support holds (u and w at any
//! support, θ too at a clamp of a conductor with bending: without, a clamp holds no slope
//! and is a pin), a second slope where the node is a slope hinge (a device on a conductor
//! without bending, [`hinged`]: θ on the node's left, then on its right), then the vertical
//! displacement y of every absorber whose host element starts at that node, in model
//! order, then the arm tips of every Stockbridge damper hosted there (per damper: the left
//! arm's tip w and θ, then the right arm's; a tip whose rotation carries no inertia has no
//! θ unknown), and on the sagged dynamic system the axial bubble α of the element that
//! starts there (the quintic frame element's three α₁, α₂, α₃), and on quintic elements
//! ([`crate::element::quintic`], [`crate::frame::quintic`]) the two interior bubbles (b₁, b₂)
//! of that element's w. Keeping each device and bubble next to its host element keeps the
//! matrices banded: the
//! half-bandwidth is 3 (taut cubic), 5 (taut quintic), 6 (sagged cubic; 5 in the static
//! problem, which condenses the bubbles), 10 (sagged quintic), a few more with devices.

use crate::element::{self, Kind};
use crate::mesh::Mesh;
use crate::model::{Model, Support};

/// The fields each node carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fields {
    /// Transverse displacement w (m) and slope θ = w' of the taut span.
    Taut,
    /// Axial displacement u (m), transverse w (m) and slope θ = dw/dX of the sagged span.
    Sagged,
}

/// Where each unknown lives in the global vector.
#[derive(Debug, Clone, PartialEq)]
pub struct DofMap {
    /// Number of unknowns.
    pub len: usize,
    /// Global index of w at each node (`None` where held).
    pub w: Vec<Option<usize>>,
    /// Global index of θ at each node (`None` where held); at a slope hinge, the slope on
    /// the node's left (the element ending there).
    pub theta: Vec<Option<usize>>,
    /// Global index of the slope on each node's right (the element starting there): the
    /// same unknown as [`theta`](Self::theta) except at a slope hinge, where the two sides
    /// have their own (see [`hinged`]).
    pub theta_after: Vec<Option<usize>>,
    /// Global index of each attachment's absorber displacement (`None` without absorber),
    /// in model order.
    pub absorber: Vec<Option<usize>>,
    /// Global index of the axial displacement u at each node (`None` where held); empty
    /// for the taut span, which has no axial unknowns.
    pub u: Vec<Option<usize>>,
    /// Global indices of each element's axial bubble amplitudes (m) on the sagged dynamic
    /// numbering (see [`number`]): the cubic frame element's one α
    /// ([`crate::frame`], `[Some(α), None, None]`) or the quintic's three
    /// ([`crate::frame::quintic`]); empty for the taut span and the static problem, where
    /// the bubbles are condensed.
    pub bubble: Vec<[Option<usize>; 3]>,
    /// Global indices of each Stockbridge damper's arm tips, in model order: (left tip w,
    /// left tip θ, right tip w, right tip θ), θ `None` for a tip without rotary inertia;
    /// all `None` in the static numbering (a damper hangs from its clamp as a weight).
    pub stockbridge: Vec<[Option<usize>; 4]>,
    /// The element of the transverse field w.
    pub element: Kind,
    /// Global indices of each element's interior bubbles (b₁, b₂) of the quintic's w (taut,
    /// or sagged dynamic); empty for the cubic and the static problem (which condenses them).
    pub interior: Vec<[Option<usize>; 2]>,
}

impl DofMap {
    /// The fields of this numbering: sagged when it has axial unknowns.
    pub fn fields(&self) -> Fields {
        if self.u.is_empty() {
            Fields::Taut
        } else {
            Fields::Sagged
        }
    }

    /// The global DOFs of element `e`'s (w₁, θ₁, w₂, θ₂).
    pub fn element_dofs(&self, e: usize) -> [Option<usize>; 4] {
        [
            self.w[e],
            self.theta_after[e],
            self.w[e + 1],
            self.theta[e + 1],
        ]
    }

    /// The global DOFs of element `e`'s transverse field in the local order of
    /// [`Kind::shape`], (w₁, θ₁, w₂, θ₂, b₁, b₂), the bubbles `None` for the cubic.
    pub fn local_dofs(&self, e: usize) -> [Option<usize>; element::LOCAL] {
        let [b1, b2] = self.interior.get(e).copied().unwrap_or([None, None]);
        [
            self.w[e],
            self.theta_after[e],
            self.w[e + 1],
            self.theta[e + 1],
            b1,
            b2,
        ]
    }

    /// The global DOFs of element `e`'s (u₁, w₁, θ₁, u₂, w₂, θ₂) on a sagged numbering.
    ///
    /// # Panics
    /// On a taut numbering (it has no u).
    pub fn frame_dofs(&self, e: usize) -> [Option<usize>; 6] {
        [
            self.u[e],
            self.w[e],
            self.theta_after[e],
            self.u[e + 1],
            self.w[e + 1],
            self.theta[e + 1],
        ]
    }

    /// The global DOFs of element `e`'s (u₁, w₁, θ₁, u₂, w₂, θ₂, α) on the sagged dynamic
    /// numbering of cubic frame elements, the local order of [`crate::frame::Vector7`].
    ///
    /// # Panics
    /// On a numbering without bubbles.
    pub fn frame_dofs_with_bubble(&self, e: usize) -> [Option<usize>; 7] {
        let d = self.frame_dofs(e);
        [d[0], d[1], d[2], d[3], d[4], d[5], self.bubble[e][0]]
    }

    /// The global DOFs of element `e`'s (u₁, w₁, θ₁, u₂, w₂, θ₂, α₁, α₂, α₃, b₁, b₂) on the
    /// sagged dynamic numbering of quintic frame elements, the local order of
    /// [`crate::frame::quintic`].
    ///
    /// # Panics
    /// On a numbering without the quintic's bubbles.
    pub fn frame_dofs_quintic(&self, e: usize) -> [Option<usize>; 11] {
        let d = self.frame_dofs(e);
        let [a1, a2, a3] = self.bubble[e];
        let [b1, b2] = self.interior[e];
        [d[0], d[1], d[2], d[3], d[4], d[5], a1, a2, a3, b1, b2]
    }

    /// The element's DOFs of the element blocks the system assembles: (w₁, θ₁, w₂, θ₂)
    /// taut cubic, (w₁, θ₁, w₂, θ₂, b₁, b₂) taut quintic, (u₁, w₁, θ₁, u₂, w₂, θ₂, α) on
    /// the sagged dynamic numbering of cubic frame elements and
    /// (u₁, w₁, θ₁, u₂, w₂, θ₂, α₁, α₂, α₃, b₁, b₂) of quintic ones, (u₁, w₁, θ₁, u₂, w₂, θ₂)
    /// on the static one.
    pub fn block_dofs(&self, e: usize) -> Vec<Option<usize>> {
        match self.fields() {
            Fields::Taut if self.interior.is_empty() => self.element_dofs(e).to_vec(),
            Fields::Taut => self.local_dofs(e).to_vec(),
            Fields::Sagged if self.bubble.is_empty() => self.frame_dofs(e).to_vec(),
            Fields::Sagged if self.element == Kind::Cubic => {
                self.frame_dofs_with_bubble(e).to_vec()
            }
            Fields::Sagged => self.frame_dofs_quintic(e).to_vec(),
        }
    }

    /// The global DOFs of element `e`'s axial field (u₁, u₂, α₁, α₂, α₃) on a sagged
    /// numbering, in the order of [`crate::frame::axial_field`] (the bubbles `None` where
    /// the numbering has none, or the element fewer than three).
    pub fn axial_element_dofs(&self, e: usize) -> [Option<usize>; 5] {
        let [a1, a2, a3] = self.bubble.get(e).copied().unwrap_or([None; 3]);
        [self.u[e], self.u[e + 1], a1, a2, a3]
    }

    /// The global DOFs of the axial field's unknowns (nodal u and the axial bubbles), each
    /// once: what a mode's axial kinetic energy is formed over.
    pub fn axial_dofs(&self) -> impl Iterator<Item = usize> + '_ {
        self.u
            .iter()
            .flatten()
            .chain(self.bubble.iter().flatten().flatten())
            .copied()
    }

    /// Number of conductor unknowns (excluding absorbers and Stockbridge arms; the
    /// quintic's bubbles are the conductor's).
    pub fn conductor_len(&self) -> usize {
        self.len
            - self.absorber.iter().flatten().count()
            - self.stockbridge.iter().flatten().flatten().count()
    }
}

/// The numbering of `model` on `mesh` with `fields` at every node and an unknown for every
/// absorber: the numbering of the dynamic system. On the sagged span every element's axial
/// bubble α is an unknown too, numbered after its first node (and that node's absorbers):
/// condensed statically, it would leave longitudinal waves the linear bar's frequency error
/// (kh)²/24; as an unknown, u is quadratic in the mass as in the stiffness, (kh)⁴/1440.
/// A taut span of quintic elements (`model.mesh.element`) numbers each element's two
/// interior bubbles there instead.
pub fn number(model: &Model, mesh: &Mesh, fields: Fields) -> DofMap {
    build(model, mesh, fields, true, false)
}

/// The numbering of the static sag problem: (u, w, θ) per node, no absorber unknowns (an
/// absorber hangs from its clamp as a weight), and u free at the right support, which the
/// static solve pulls with H and brings back onto the support through the unstretched length.
pub fn number_static(model: &Model, mesh: &Mesh) -> DofMap {
    build(model, mesh, Fields::Sagged, false, true)
}

/// The nodes of `model` on `mesh` that are slope hinges: on a conductor without bending
/// (EI = 0), every inner node that carries a point mass or an absorber.
///
/// There the slope jumps (by M ω² w/T at a point mass in a mode; by the device's weight
/// over H in a sagged span's static state), which a C¹ element cannot follow at a node: the
/// frequency error was set by the kink, far above the smooth mode's estimate (3 kg on a
/// 20 m string: 1.8e-4 off the exact root, estimated 7e-15). With its own slope on each
/// side of the node, each side is smooth again, and the estimate holds. With bending the
/// slope is continuous (the kink is a √(EI/T) layer, which the mesh grades into).
pub fn hinged(model: &Model, mesh: &Mesh) -> Vec<bool> {
    let nodes = mesh.x.len();
    let mut out = vec![false; nodes];
    if model.conductor.flexural_rigidity_nm2 > 0.0 {
        return out;
    }
    let tol = 1e-9 * model.conductor.length_m;
    for a in model
        .attachments
        .iter()
        .filter(|a| a.mass_kg > 0.0 || a.absorber.is_some())
    {
        let i = mesh.x.partition_point(|&x| x < a.position_m - tol);
        if i > 0 && i + 1 < nodes && (mesh.x[i] - a.position_m).abs() <= tol {
            out[i] = true;
        }
    }
    out
}

fn build(
    model: &Model,
    mesh: &Mesh,
    fields: Fields,
    absorbers: bool,
    free_right_u: bool,
) -> DofMap {
    let nodes = mesh.x.len();
    let last = nodes - 1;
    let host: Vec<usize> = model
        .attachments
        .iter()
        .map(|a| mesh.locate(a.position_m).0)
        .collect();
    let sb_host: Vec<usize> = model
        .stockbridges
        .iter()
        .map(|s| mesh.locate(s.position_m).0)
        .collect();
    let sagged = fields == Fields::Sagged;
    let bending = model.conductor.flexural_rigidity_nm2 > 0.0;
    let mut next = 0usize;
    let mut take = || {
        next += 1;
        next - 1
    };
    let mut u = vec![None; if sagged { nodes } else { 0 }];
    let mut w = vec![None; nodes];
    let mut theta = vec![None; nodes];
    let mut theta_after = vec![None; nodes];
    let hinge = hinged(model, mesh);
    let mut absorber = vec![None; model.attachments.len()];
    // the dynamic sagged numbering carries the bubbles (see `number`)
    let bubbles = sagged && absorbers;
    let mut bubble = vec![[None; 3]; if bubbles { nodes - 1 } else { 0 }];
    let mut stockbridge = vec![[None; 4]; model.stockbridges.len()];
    let kind = crate::mesh::element_of(model);
    // the static problem condenses every interior unknown
    let interiors = kind.interior() > 0 && (!sagged || absorbers);
    let mut interior = vec![[None; 2]; if interiors { nodes - 1 } else { 0 }];
    let axial_bubbles = match kind {
        Kind::Cubic => 1,
        Kind::Quintic => 3,
    };
    for i in 0..nodes {
        let end = if i == 0 {
            Some(model.left)
        } else if i == last {
            Some(model.right)
        } else {
            None
        };
        if sagged && (end.is_none() || (free_right_u && i == last)) {
            u[i] = Some(take());
        }
        if end.is_none() {
            w[i] = Some(take());
        }
        // a conductor without bending holds no moment, so a clamp holds no slope on it
        if end != Some(Support::Clamped) || !bending {
            theta[i] = Some(take());
        }
        theta_after[i] = if hinge[i] { Some(take()) } else { theta[i] };
        if absorbers && i < last {
            for (a, att) in model.attachments.iter().enumerate() {
                if att.absorber.is_some() && host[a] == i {
                    absorber[a] = Some(take());
                }
            }
            for (k, sb) in model.stockbridges.iter().enumerate() {
                if sb_host[k] == i {
                    for (side, arm) in sb.damper.arms.iter().enumerate() {
                        stockbridge[k][2 * side] = Some(take());
                        if arm.matrices().rotation {
                            stockbridge[k][2 * side + 1] = Some(take());
                        }
                    }
                }
            }
        }
        if bubbles && i < last {
            for slot in bubble[i].iter_mut().take(axial_bubbles) {
                *slot = Some(take());
            }
        }
        if !interior.is_empty() && i < last {
            interior[i] = [Some(take()), Some(take())];
        }
    }
    DofMap {
        len: next,
        w,
        theta,
        theta_after,
        absorber,
        u,
        bubble,
        stockbridge,
        element: kind,
        interior,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(left: &str, right: &str) -> Model {
        Model::from_toml_str(
            &format!(
                "[conductor]\nlength = 4.0\nmass_per_length = 1.0\ntension = 100.0\n\
                 flexural_rigidity = 1.0\naxial_rigidity = 1e6\n\
                 [supports]\nleft = \"{left}\"\nright = \"{right}\"\n\
                 [[attachments]]\nposition = 1.5\nabsorber = {{ mass = 0.1, stiffness = 10.0, damping = 0.0 }}\n\
                 [[attachments]]\nposition = 2.5\nmass = 0.2\n\
                 [mesh]\nelement = \"cubic\"\n"
            ),
            "t.toml",
        )
        .unwrap()
    }

    #[test]
    fn numbering_runs_node_by_node_with_each_absorber_after_its_host_node() {
        let m = model("pinned", "clamped");
        let mesh = Mesh::uniform(4.0, 4);
        // taut: θ₀ | w₁ θ₁ y | w₂ θ₂ | w₃ θ₃ | (clamped end holds both)
        let d = number(&m, &mesh, Fields::Taut);
        assert_eq!(d.len, 8);
        assert_eq!(d.theta, vec![Some(0), Some(2), Some(5), Some(7), None]);
        assert_eq!(d.w, vec![None, Some(1), Some(4), Some(6), None]);
        assert_eq!(d.absorber, vec![Some(3), None]);
        assert_eq!(d.fields(), Fields::Taut);
        assert_eq!(d.conductor_len(), 7);
        // sagged: θ₀ α₀ | u₁ w₁ θ₁ y α₁ | u₂ w₂ θ₂ α₂ | u₃ w₃ θ₃ α₃ |
        let s = number(&m, &mesh, Fields::Sagged);
        assert_eq!(s.len, 15);
        assert_eq!(s.u, vec![None, Some(2), Some(7), Some(11), None]);
        assert_eq!(s.absorber, vec![Some(5), None]);
        assert_eq!(
            s.bubble.iter().map(|b| b[0]).collect::<Vec<_>>(),
            vec![Some(1), Some(6), Some(10), Some(14)]
        );
        assert!(s.bubble.iter().all(|b| b[1..] == [None, None]));
        assert_eq!(
            s.frame_dofs(0),
            [None, None, Some(0), Some(2), Some(3), Some(4)]
        );
        assert_eq!(s.frame_dofs_with_bubble(3)[6], Some(14));
        // static: no absorber, u free at the right support
        let st = number_static(&m, &mesh);
        assert_eq!(st.len, 11);
        assert_eq!(st.u[4], Some(10));
        assert_eq!(st.absorber, vec![None, None]);
    }

    #[test]
    fn a_device_on_a_string_is_a_slope_hinge_with_a_slope_on_each_side() {
        let mut m = model("pinned", "clamped");
        m.conductor.flexural_rigidity_nm2 = 0.0;
        let mesh = Mesh {
            x: vec![0.0, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0],
        };
        assert_eq!(
            hinged(&m, &mesh),
            vec![false, false, true, false, true, false, false]
        );
        // θ₀ | w₁ θ₁ | w₂ θ₂⁻ θ₂⁺ y | w₃ θ₃ | w₄ θ₄⁻ θ₄⁺ | w₅ θ₅ | θ₆ (a clamp holds no
        // slope without bending)
        let d = number(&m, &mesh, Fields::Taut);
        assert_eq!(d.len, 15);
        assert_eq!(d.theta[6], Some(14));
        assert_eq!(d.theta[2], Some(4));
        assert_eq!(d.theta_after[2], Some(5));
        assert_eq!(d.absorber, vec![Some(6), None]);
        assert_eq!(d.theta_after[1], d.theta[1]);
        // the element ending at the hinge takes θ⁻, the one starting there θ⁺
        assert_eq!(d.element_dofs(1), [Some(1), Some(2), Some(3), Some(4)]);
        assert_eq!(d.element_dofs(2), [Some(3), Some(5), Some(7), Some(8)]);
        // the sagged numberings, dynamic and static, hinge the same nodes
        let s = number(&m, &mesh, Fields::Sagged);
        let st = number_static(&m, &mesh);
        for d in [&s, &st] {
            assert_ne!(d.theta[2], d.theta_after[2]);
            assert_eq!(d.theta[3], d.theta_after[3]);
            assert_eq!(d.frame_dofs(2)[2], d.theta_after[2]);
            assert_eq!(d.frame_dofs(1)[5], d.theta[2]);
        }
        // with bending, no hinge
        m.conductor.flexural_rigidity_nm2 = 1.0;
        assert!(!hinged(&m, &mesh).contains(&true));
        let d = number(&m, &mesh, Fields::Taut);
        assert_eq!(d.theta, d.theta_after);
        assert_eq!(d.theta[6], None);
    }

    #[test]
    fn quintic_bubbles_follow_their_element_s_left_node_and_its_devices() {
        let mut m = model("pinned", "clamped");
        m.mesh.element = Some(Kind::Quintic);
        let mesh = Mesh::uniform(4.0, 4);
        // θ₀ b b | w₁ θ₁ y b b | w₂ θ₂ b b | w₃ θ₃ b b | (clamped end holds both)
        let d = number(&m, &mesh, Fields::Taut);
        assert_eq!(d.len, 16);
        assert_eq!(d.theta, vec![Some(0), Some(4), Some(9), Some(13), None]);
        assert_eq!(d.absorber, vec![Some(5), None]);
        assert_eq!(
            d.interior,
            vec![
                [Some(1), Some(2)],
                [Some(6), Some(7)],
                [Some(10), Some(11)],
                [Some(14), Some(15)]
            ]
        );
        assert_eq!(d.conductor_len(), 15);
        assert_eq!(
            d.local_dofs(1),
            [Some(3), Some(4), Some(8), Some(9), Some(6), Some(7)]
        );
        // half-bandwidth 5 on a bare element (w₁ … θ₂ span six consecutive unknowns)
        let e = d.local_dofs(2).map(|x| x.unwrap());
        assert_eq!(e.iter().max().unwrap() - e.iter().min().unwrap(), 5);
        // the sagged quintic: u w θ per node, then per element α₁ α₂ α₃ b₁ b₂ after its
        // left node's devices; the static numbering condenses them all
        m.gravity = Some(crate::model::Gravity { g_m_s2: 9.81 });
        let s = number(&m, &mesh, Fields::Sagged);
        // θ₀ α α α b b | u₁ w₁ θ₁ y α α α b b | u₂ w₂ θ₂ α α α b b | u₃ w₃ θ₃ α α α b b |
        assert_eq!(s.len, 4 * 5 + 3 * 3 + 1 + 1);
        assert_eq!(s.element, Kind::Quintic);
        assert_eq!(s.bubble[1], [Some(10), Some(11), Some(12)]);
        assert_eq!(s.interior[1], [Some(13), Some(14)]);
        assert_eq!(
            s.frame_dofs_quintic(1),
            [
                Some(6),
                Some(7),
                Some(8),
                Some(15),
                Some(16),
                Some(17),
                Some(10),
                Some(11),
                Some(12),
                Some(13),
                Some(14)
            ]
        );
        assert_eq!(s.axial_dofs().count(), 3 + 4 * 3);
        let st = number_static(&m, &mesh);
        assert!(st.interior.is_empty() && st.bubble.is_empty());
        assert_eq!(st.len, 3 * 3 + 1 + 1);
    }
}
