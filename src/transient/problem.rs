//! The transient problem: the fixed system from [`crate::fe`], its effective matrix factored
//! once, the loads, the moving devices and what to record.

use super::movers::Mover;
use super::plan::{fixed_part, mesh_for, plan};
use super::scheme::Coefficients;
use super::sweeps::Diagonals;
use super::{Plan, RobotUpdate, Scheme, Settings, TimeDamping};
use crate::banded::{BandLdl, BandMatrix, BlockedLdl};
use crate::error::{Error, SolveError};
use crate::fe::{self, PointCoupling, System};
use crate::mesh::Mesh;
use crate::model::Model;
use crate::sparse::SymCsc;
use std::f64::consts::PI;

/// A fixed absorber of the assembled system.
#[derive(Debug, Clone)]
pub(super) struct FixedAbsorber {
    pub(super) index: usize,
    pub(super) dof: usize,
    pub(super) coupling: PointCoupling,
}

/// A harmonic point force.
#[derive(Debug, Clone)]
pub(super) struct Load {
    pub(super) coupling: PointCoupling,
    pub(super) amplitude_n: f64,
    pub(super) omega: f64,
}

impl Load {
    pub(super) fn at(&self, t: f64) -> f64 {
        self.amplitude_n * (self.omega * t).sin()
    }
}

/// A transient problem: the fixed system, its effective matrix factored once, the loads,
/// the moving devices and what to record. Run it with [`Transient::run`].
#[derive(Debug, Clone)]
pub struct Transient {
    pub(super) name: String,
    pub(super) sys: System,
    pub(super) plan: Plan,
    pub(super) scheme: Scheme,
    pub(super) coef: Coefficients,
    pub(super) damping: TimeDamping,
    pub(super) m: BandMatrix<f64>,
    pub(super) c: BandMatrix<f64>,
    pub(super) k: BandMatrix<f64>,
    /// `m` and `c` by diagonals, for the products of every step.
    pub(super) m_diagonals: Diagonals,
    /// `c` by diagonals.
    pub(super) c_diagonals: Diagonals,
    pub(super) c_total: SymCsc,
    pub(super) k_eff: BandMatrix<f64>,
    pub(super) ldl: BandLdl<f64>,
    /// `ldl` regrouped for the solve of every step.
    pub(super) blocked: BlockedLdl,
    pub(super) loads: Vec<Load>,
    pub(super) movers: Vec<Mover>,
    pub(super) absorbers: Vec<FixedAbsorber>,
    pub(super) fixed_index: Vec<usize>,
    pub(super) names: Vec<String>,
    pub(super) probes: Vec<PointCoupling>,
    pub(super) stations: Vec<PointCoupling>,
    pub(super) robot_update: RobotUpdate,
    pub(super) mesh_tolerance: Option<f64>,
    pub(super) mass_per_length_kg_m: f64,
    pub(super) warnings: Vec<String>,
}

impl Transient {
    /// The transient of `model` under `settings`, on the automatic mesh ([`mesh_for`]).
    ///
    /// # Errors
    /// As [`plan`] (input errors), and for ζ without frequencies to fit it at; with
    /// `[gravity]`, a static solve that fails is a [`SolveError`] inside the [`Error`].
    pub fn new(model: &Model, settings: &Settings) -> Result<Self, Error> {
        let p = plan(model, settings)?;
        let choice = mesh_for(model, &p);
        choice.require_resolved(model)?;
        let tol = choice.tolerance;
        let mut t = Self::build(model, settings, p, choice.mesh)?;
        if !choice.fixed_by_model {
            t.mesh_tolerance = Some(tol);
        }
        Ok(t)
    }

    /// The transient of `model` under `settings` on a given `mesh` of the span.
    ///
    /// # Errors
    /// As [`Transient::new`].
    pub fn with_mesh(model: &Model, settings: &Settings, mesh: Mesh) -> Result<Self, Error> {
        let p = plan(model, settings)?;
        Self::build(model, settings, p, mesh)
    }

    pub(super) fn build(
        model: &Model,
        settings: &Settings,
        plan: Plan,
        mesh: Mesh,
    ) -> Result<Self, Error> {
        let damping = TimeDamping::resolve(model, settings.zeta_fit_hz)?;
        let fixed = fixed_part(model);
        let mut warnings = plan.warnings.clone();
        // with [gravity], the linear dynamics about the sagged static state of the fixed
        // devices (a moving device's weight is not in that state)
        if model.gravity.is_some() && fixed.attachments.len() != model.attachments.len() {
            warnings.push(
                "[gravity]: the static sag includes the fixed devices only, not the moving ones"
                    .into(),
            );
        }
        if model
            .attachments
            .iter()
            .any(|a| matches!(a.motion, Some(crate::model::Motion::Steps(_))))
        {
            // a jump moves the device's mass (and its absorber's spring) to a new point of the
            // conductor between two steps, with the conductor's state unchanged: the stored
            // energy jumps with it, and the energy residual shows the jump as a drive's work
            warnings.push(
                "motion steps: each jump re-couples the device at its new position in one time step; \
                 the stored energy jumps there (not momentum-conserving), which the energy residual \
                 counts as work done by the drive"
                    .into(),
            );
        }
        let sys = fe::discretise(&fixed, mesh)?;
        let coef = Coefficients::new(settings.scheme.parameters(), plan.dt_s);
        let mut c_total = sys
            .c_devices
            .combine(1.0, &sys.m_conductor, damping.alpha_per_s);
        c_total = c_total.combine(1.0, &sys.k_conductor, damping.beta_s);
        if damping.loss_coefficient_s > 0.0 {
            c_total = c_total.combine(1.0, &sys.bending_stiffness(), damping.loss_coefficient_s);
        }
        if let Some(loss) = &sys.messenger_loss {
            // the messengers' hysteretic loss as its equivalent viscous damping (damping.rs)
            c_total = c_total.combine(1.0, &loss.viscous, 1.0);
        }
        let pattern = sys.k.pattern().clone();
        let k_eff = BandMatrix::from_terms(
            &pattern,
            &[
                (&sys.m, coef.mass),
                (&c_total, coef.damping),
                (&sys.k, coef.stiffness),
            ],
        );
        let ldl = BandLdl::factor(k_eff.clone()).map_err(|e| {
            SolveError::breakdown(
                e,
                format!(
                    "the effective matrix is singular (relative pivot {:.1e} at unknown {})",
                    e.relative_pivot, e.row
                ),
            )
        })?;
        let loads = model
            .forces
            .iter()
            .zip(&sys.forces)
            .map(|(f, c)| Load {
                coupling: c.clone(),
                amplitude_n: f.amplitude_n,
                omega: 2.0 * PI * f.frequency_hz,
            })
            .collect();
        let fixed_index: Vec<usize> = model
            .attachments
            .iter()
            .enumerate()
            .filter(|(_, a)| a.motion.is_none())
            .map(|(i, _)| i)
            .collect();
        let movers = model
            .attachments
            .iter()
            .enumerate()
            .filter_map(|(i, a)| {
                a.motion.as_ref().map(|m| Mover {
                    index: i,
                    rest_m: a.position_m,
                    mass_kg: a.mass_kg,
                    absorber: a.absorber.clone(),
                    motion: m.clone(),
                })
            })
            .collect();
        let absorbers = fixed_index
            .iter()
            .enumerate()
            .filter_map(|(k, &i)| {
                sys.dofs.absorber[k].map(|dof| FixedAbsorber {
                    index: i,
                    dof,
                    coupling: sys.attachments[k].clone(),
                })
            })
            .collect();
        let length = sys.mesh.length();
        let n_st = settings.stations;
        let stations = (0..n_st)
            .map(|i| {
                let x = if i + 1 == n_st {
                    length
                } else {
                    length * i as f64 / (n_st - 1) as f64
                };
                sys.coupling_at(x)
            })
            .collect();
        let probes = settings
            .probes_m
            .iter()
            .map(|&x| sys.coupling_at(x))
            .collect();
        let m = BandMatrix::from_terms(sys.m.pattern(), &[(&sys.m, 1.0)]);
        let c = BandMatrix::from_terms(c_total.pattern(), &[(&c_total, 1.0)]);
        let band = m.half_bandwidth().max(c.half_bandwidth());
        Ok(Self {
            name: model.name.clone(),
            m_diagonals: Diagonals::new(&m, band),
            c_diagonals: Diagonals::new(&c, band),
            m,
            c,
            k: BandMatrix::from_terms(sys.k.pattern(), &[(&sys.k, 1.0)]),
            sys,
            plan,
            scheme: settings.scheme,
            coef,
            damping,
            c_total,
            k_eff,
            blocked: BlockedLdl::new(ldl.clone()),
            ldl,
            loads,
            movers,
            absorbers,
            fixed_index,
            names: model.attachments.iter().map(|a| a.name.clone()).collect(),
            probes,
            stations,
            robot_update: settings.robot_update,
            mesh_tolerance: None,
            mass_per_length_kg_m: model.conductor.mass_per_length_kg_m,
            warnings,
        })
    }

    /// The fixed system (moving devices left out).
    pub fn system(&self) -> &System {
        &self.sys
    }

    /// The time grid.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The scheme.
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// The damping as applied.
    pub fn damping(&self) -> &TimeDamping {
        &self.damping
    }

    /// The combined damping matrix C of the fixed system (N s/m …).
    pub fn damping_matrix(&self) -> &SymCsc {
        &self.c_total
    }

    /// How moving devices update the effective matrix.
    pub fn robot_update(&self) -> RobotUpdate {
        self.robot_update
    }

    /// The relative frequency tolerance the automatic mesh was chosen with, if it was.
    pub fn mesh_tolerance(&self) -> Option<f64> {
        self.mesh_tolerance
    }

    /// Warnings about the grid, the window's steadiness and what is left out.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = self.warnings.clone();
        let t0 = (self.plan.steps - self.plan.window_steps) as f64 * self.plan.dt_s;
        // the Rayleigh decay rate (α + βω²)/2 is least for the lowest mode
        let f1 = self.lowest_mode_estimate_hz();
        let sigma = self.damping.decay_rate_per_s(f1);
        if sigma == 0.0 {
            w.push(format!(
                "the conductor is undamped: the free vibration started at t = 0 does not decay \
                 (only absorber dashpots dissipate), and the RMS window from {t0:.4} s holds it"
            ));
        } else if (-sigma * t0).exp() > 1e-2 {
            w.push(format!(
                "the free vibration of the lowest conductor mode (≈ {f1:.4} Hz) decays as exp(−{sigma:.4} t) \
                 or faster: up to {:.1} % of it remains when the RMS window starts at {t0:.4} s; \
                 run longer for a steady state",
                100.0 * (-sigma * t0).exp()
            ));
        }
        w
    }

    /// The bare span's fundamental as a pinned–pinned beam (Hz): the lowest mode the
    /// conductor damping acts on, to within the devices' and the ends' effect.
    pub(super) fn lowest_mode_estimate_hz(&self) -> f64 {
        crate::analytic::pinned_beam_frequency_hz(
            1,
            self.sys.mesh.length(),
            self.sys.tension_n,
            self.sys.ei_nm2,
            self.mass_per_length_kg_m,
        )
    }

    /// Model name.
    pub fn model_name(&self) -> &str {
        &self.name
    }
}
