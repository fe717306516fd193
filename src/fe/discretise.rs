//! The one door from a model and a mesh to a system: the only place that reads
//! `model.gravity`.
//!
//! Without `[gravity]` the span is taut: (w, θ) Hermite elements under the tension T, cubic
//! or quintic (`[mesh] element`; the quintic adds two interior bubbles per element).
//! With it, the static sag under the conductor's and the devices' weight is solved first
//! ([`crate::statics`]) on the frame element of `[mesh] element` ([`crate::frame`], or
//! [`crate::frame::quintic`] whose interior unknowns the dynamic system keeps), then the
//! system is linearised about that state: K is each
//! element's tangent (bending, the tension of each element, and the axial stiffness EA
//! coupled to the transverse motion through the static slope, which is what raises the
//! symmetric in-plane modes: Irvine's effect), M the conductor's mass in u and w, the
//! devices' masses (in-span masses move in u and w; a suspended absorber's mass moves with
//! its clamp in u and on its spring in the vertical), and the absorber springs and dashpots
//! as on the taut span. Stockbridge dampers' arms join both kinds of span the same way
//! ([`coupling::add_stockbridges`]); on the sagged span their weight hangs from the clamp in
//! the static solve.

use super::coupling::{self, ClampCoupling, PointCoupling};
use super::dofs::{self, DofMap, Fields};
use super::system::{Prestress, System};
use super::{scatter, PARALLEL_ELEMENTS};
use crate::element;
use crate::error::SolveError;
use crate::frame;
use crate::mesh::Mesh;
use crate::model::Model;
use crate::sparse::SymCsc;
use crate::statics::{self, StaticSettings, StaticState};
use rayon::prelude::*;
use std::sync::Arc;

/// The system of `model` on `mesh`: taut, or linearised about the sagged static state when
/// the model has `[gravity]`.
///
/// # Errors
/// A [`SolveError`] when the static solve of a `[gravity]` model fails (a taut span always
/// assembles).
pub fn discretise(model: &Model, mesh: Mesh) -> Result<System, SolveError> {
    Ok(discretise_with_state(model, mesh)?.0)
}

/// [`discretise`], also returning the static state a `[gravity]` model's system is
/// linearised about (`None` for a taut span).
///
/// # Errors
/// As [`discretise`].
pub fn discretise_with_state(
    model: &Model,
    mesh: Mesh,
) -> Result<(System, Option<StaticState>), SolveError> {
    match model.gravity {
        None => Ok((taut(model, mesh), None)),
        Some(_) => {
            let state = static_state(model, mesh.clone())?;
            Ok((sagged(model, mesh, &state), Some(state)))
        }
    }
}

/// The static sag of a `[gravity]` model on `mesh`, with the default Newton controls.
///
/// # Errors
/// A [`SolveError`] when the model cannot be prestressed or Newton does not converge.
pub fn static_state(model: &Model, mesh: Mesh) -> Result<StaticState, SolveError> {
    statics::solve(model, mesh, &StaticSettings::default())
}

/// Empty matrices on the pattern of `dofs`, with the couplings of the model's devices and
/// forces: the part every system shares.
struct Frame {
    attachments: Vec<PointCoupling>,
    clamps: Vec<ClampCoupling>,
    forces: Vec<PointCoupling>,
    k: SymCsc,
    m: SymCsc,
    c: SymCsc,
}

impl Frame {
    fn new(model: &Model, mesh: &Mesh, dofs: &DofMap) -> Frame {
        let (attachments, forces) = coupling::couplings(model, mesh, dofs);
        let clamps = coupling::clamp_couplings(model, mesh, dofs);
        let pattern = scatter::pattern(dofs, mesh, &attachments, &clamps);
        Frame {
            attachments,
            clamps,
            forces,
            k: SymCsc::zeros(pattern.clone()),
            m: SymCsc::zeros(pattern.clone()),
            c: SymCsc::zeros(pattern),
        }
    }

    /// Adds the devices to the conductor's matrices (already scattered) and finishes the
    /// system.
    fn finish(
        mut self,
        model: &Model,
        mesh: Mesh,
        dofs: DofMap,
        tension_n: f64,
        prestress: Option<Arc<Prestress>>,
    ) -> System {
        let (k_conductor, m_conductor) = (self.k.clone(), self.m.clone());
        coupling::add_devices(
            model,
            &dofs,
            &self.attachments,
            &mut self.k,
            &mut self.m,
            &mut self.c,
        );
        let messenger_loss =
            coupling::add_stockbridges(model, &dofs, &self.clamps, &mut self.k, &mut self.m);
        let axial_mass_decoupled = System::axial_mass_is_decoupled(&dofs, &self.m);
        System {
            axial_mass_decoupled,
            mesh,
            dofs,
            k: self.k,
            m: self.m,
            c_devices: self.c,
            k_conductor,
            m_conductor,
            ei_nm2: model.conductor.flexural_rigidity_nm2,
            tension_n,
            absorber_stiffness: model
                .attachments
                .iter()
                .map(|a| a.absorber.as_ref().map(|b| b.stiffness_n_m))
                .collect(),
            stockbridge_arms: model.stockbridges.iter().map(|s| s.damper.arms).collect(),
            attachments: self.attachments,
            stockbridges: self.clamps,
            messenger_loss,
            forces: self.forces,
            prestress,
        }
    }
}

/// The taut span: Hermite bending and tension stiffness, consistent mass, on the cubic or
/// the quintic element (`[mesh] element`).
fn taut(model: &Model, mesh: Mesh) -> System {
    let c = &model.conductor;
    let (ei, t, mu) = (c.flexural_rigidity_nm2, c.tension_n, c.mass_per_length_kg_m);
    let dofs = dofs::number(model, &mesh, Fields::Taut);
    let mut f = Frame::new(model, &mesh, &dofs);
    for e in 0..mesh.elements() {
        let h = mesh.element_length(e);
        match dofs.element {
            element::Kind::Cubic => {
                let d = dofs.element_dofs(e);
                let (kb, mb) = (element::stiffness(h, ei, t), element::mass(h, mu));
                scatter::add_blocks(&mut f.k, &mut f.m, &d, &kb, &mb);
            }
            element::Kind::Quintic => {
                let d = dofs.local_dofs(e);
                let kb = element::quintic::stiffness(h, ei, t);
                let mb = element::quintic::mass(h, mu);
                scatter::add_blocks(&mut f.k, &mut f.m, &d, &kb, &mb);
            }
        }
    }
    f.finish(model, mesh, dofs, c.tension_n, None)
}

/// The span linearised about the static state `state` (solved on `mesh`).
fn sagged(model: &Model, mesh: Mesh, state: &StaticState) -> System {
    let dofs = dofs::number(model, &mesh, Fields::Sagged);
    let mut f = Frame::new(model, &mesh, &dofs);
    let sec = state.section;
    let mu = state.mass_per_reference_length_kg_m;
    // each element's linearisation is its own (the state's nodes, its interior): built in
    // parallel, then scattered in element order, so the sums are the same bits
    let local = |e: usize| {
        let (a, b) = (state.nodes[e], state.nodes[e + 1]);
        [a[0], a[1], state.theta_after[e], b[0], b[1], b[2]]
    };
    let (mut elements, mut quintic) = (Vec::new(), Vec::new());
    match dofs.element {
        element::Kind::Cubic => {
            // the tangent and the consistent mass with the axial bubble as an unknown
            // (see `dofs::number`): quadratic u in both, so neither longitudinal waves
            // nor the stretching of transverse modes lose the h⁴ convergence
            elements = (0..mesh.elements())
                .into_par_iter()
                .with_min_len(PARALLEL_ELEMENTS)
                .map(|e| frame::Linearisation::new(mesh.element_length(e), &local(e), &sec))
                .collect();
            for (e, lin) in elements.iter().enumerate() {
                let d = dofs.frame_dofs_with_bubble(e);
                let mb = lin.mass_with_bubble(mu);
                scatter::add_blocks(&mut f.k, &mut f.m, &d, &lin.tangent, &mb);
            }
        }
        element::Kind::Quintic => {
            // every interior unknown kept, in the mass as in the stiffness
            quintic = (0..mesh.elements())
                .into_par_iter()
                .with_min_len(PARALLEL_ELEMENTS)
                .map(|e| {
                    let (h, interior) = (mesh.element_length(e), &state.element_interior[e]);
                    frame::quintic::Linearisation::new(h, &local(e), interior, &sec)
                })
                .collect();
            for (e, lin) in quintic.iter().enumerate() {
                let d = dofs.frame_dofs_quintic(e);
                let mb = lin.mass(mu);
                scatter::add_blocks(&mut f.k, &mut f.m, &d, &lin.tangent, &mb);
            }
        }
    }
    let prestress = Arc::new(Prestress {
        elements,
        quintic,
        section: sec,
        mass_per_reference_length_kg_m: mu,
    });
    f.finish(
        model,
        mesh,
        dofs,
        state.horizontal_tension_n,
        Some(prestress),
    )
}
