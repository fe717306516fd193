//! `spanfe static`: the sagged conductor under gravity as one document ([`StaticDoc`]),
//! written as a table, a CSV or JSON.
//!
//! CSV layout: one row per profile station, then one per attachment, told apart by the
//! `kind` column (`station` | `attachment`); columns `kind, name, x_m, sag_m, slope,
//! tension_n, position_m, weight_n` (`name`, `position_m` and `weight_n` empty on stations).

use super::{csv_name, fmt_full, fmt_sig, Document};
use crate::mesh::MeshChoice;
use crate::model::Model;
use crate::statics::{closed_form, NewtonRecord, Reaction, StaticPoint, StaticState};
use serde::Serialize;
use std::fmt::Write as _;

const CONVENTION: &str =
    "x_m: horizontal distance from the left support; sag_m: vertical distance \
     below the chord between the (level) supports, positive downwards; slope: d(sag)/dx; \
     tension_n: axial tension of the conductor; device positions are material points of the \
     conductor (the model's `position`), which sag moves horizontally to horizontal_position_m";

/// A device on the sagged conductor.
#[derive(Debug, Clone, Serialize)]
pub struct StaticAttachmentDoc {
    /// Attachment label.
    pub name: String,
    /// The model's position: a material point of the conductor (m of unstretched length).
    pub position_m: f64,
    /// Where sag has moved it horizontally (m from the left support).
    pub horizontal_position_m: f64,
    /// Sag below the chord (m, downwards).
    pub sag_m: f64,
    /// d(sag)/dx (–).
    pub slope: f64,
    /// The slope as an angle (rad).
    pub slope_rad: f64,
    /// Axial tension there (N).
    pub tension_n: f64,
    /// The device's weight (N).
    pub weight_n: f64,
    /// Static stretch of its absorber's spring (m); key absent without an absorber.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub absorber_static_extension_m: Option<f64>,
}

/// Both support reactions.
#[derive(Debug, Clone, Serialize)]
pub struct ReactionsDoc {
    /// At the left support.
    pub left: Reaction,
    /// At the right support.
    pub right: Reaction,
}

/// Closed forms of the bare conductor at the model's H.
#[derive(Debug, Clone, Serialize)]
pub struct BareConductorDoc {
    /// m g L²/8H (m).
    pub parabolic_midspan_sag_m: f64,
    /// The catenary's midspan sag (m).
    pub catenary_midspan_sag_m: f64,
}

/// The Newton–Raphson solve of the sag.
#[derive(Debug, Clone, Serialize)]
pub struct StaticSolverDoc {
    /// What was solved and how.
    pub method: &'static str,
    /// Gravity load steps.
    pub load_steps: usize,
    /// Newton iterations in all.
    pub iterations: usize,
    /// Final relative residual.
    pub residual: f64,
    /// Every iteration.
    pub history: Vec<NewtonRecord>,
}

/// The mesh of the static solve.
#[derive(Debug, Clone, Serialize)]
pub struct StaticMeshDoc {
    /// The frame element, `cubic` ([`crate::frame`]) or `quintic` ([`crate::frame::quintic`]).
    pub element: &'static str,
    /// Number of elements.
    pub elements: usize,
    /// Longest element (m).
    pub max_element_length_m: f64,
    /// Whether the mesh was chosen by the error model.
    pub automatic: bool,
}

/// What the table shows beside the document's numbers (not in the JSON).
#[derive(Debug, Clone)]
pub struct StaticContext {
    /// Span (m), horizontal tension (N), mass (kg/m), EI (N m²).
    pub conductor: [f64; 4],
    /// The end conditions, `pinned` or `clamped`.
    pub ends: [&'static str; 2],
    /// Smallest axial tension along the span (N).
    pub min_tension_n: f64,
}

/// The sagged state: what `spanfe static` reports.
#[derive(Debug, Clone, Serialize)]
pub struct StaticDoc {
    /// The model's name.
    pub model: String,
    /// The model file.
    pub source: String,
    /// Profile stations, horizontal (m).
    pub x_m: Vec<f64>,
    /// Sag at each station (m).
    pub sag_m: Vec<f64>,
    /// Slope at each station (–).
    pub slope: Vec<f64>,
    /// Axial tension at each station (N).
    pub tension_n: Vec<f64>,
    /// Sag at midspan (m).
    pub midspan_sag_m: f64,
    /// Largest sag (m).
    pub max_sag_m: f64,
    /// Where it is (m).
    pub max_sag_position_m: f64,
    /// Largest sag over the span (–).
    pub sag_to_span: f64,
    /// Each device, in model order.
    pub attachments: Vec<StaticAttachmentDoc>,
    /// Horizontal tension, held (N).
    pub horizontal_tension_n: f64,
    /// Largest axial tension (N).
    pub max_tension_n: f64,
    /// Support reactions.
    pub reactions: ReactionsDoc,
    /// Conductor and device weight (N).
    pub weight_n: f64,
    /// Unstretched conductor length (m).
    pub unstretched_length_m: f64,
    /// Arc length of the sagged conductor (m).
    pub arc_length_m: f64,
    /// EA (N).
    pub axial_rigidity_n: f64,
    /// Gravity (m/s²).
    pub g_m_s2: f64,
    /// Irvine's λ² of the bare conductor (–).
    pub irvine_lambda_squared: f64,
    /// Closed forms of the bare conductor.
    pub bare_conductor: BareConductorDoc,
    /// The solve.
    pub solver: StaticSolverDoc,
    /// The mesh.
    pub mesh: StaticMeshDoc,
    /// Sign convention.
    pub convention: &'static str,
    /// The table's header context (not in the JSON).
    #[serde(skip)]
    pub context: StaticContext,
}

impl StaticDoc {
    /// The document of `state` of `model` sampled at `profile`.
    pub fn new(
        model: &Model,
        choice: &MeshChoice,
        state: &StaticState,
        profile: &[StaticPoint],
    ) -> StaticDoc {
        let c = &model.conductor;
        let (m, l, h) = (c.mass_per_length_kg_m, c.length_m, c.tension_n);
        let g = state.g_m_s2;
        let max = state.max_sag();
        let attachments = model
            .attachments
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let p = state.attachment(i);
                StaticAttachmentDoc {
                    name: a.name.clone(),
                    position_m: a.position_m,
                    horizontal_position_m: p.x_m,
                    sag_m: p.sag_m,
                    slope: p.slope,
                    slope_rad: p.slope.atan(),
                    tension_n: p.tension_n,
                    weight_n: state.devices[i].weight_n,
                    absorber_static_extension_m: a
                        .absorber
                        .as_ref()
                        .map(|ab| ab.mass_kg * g / ab.stiffness_n_m),
                }
            })
            .collect();
        let column = |f: fn(&StaticPoint) -> f64| profile.iter().map(f).collect::<Vec<_>>();
        StaticDoc {
            model: model.name.clone(),
            source: model.source.clone(),
            x_m: column(|p| p.x_m),
            sag_m: column(|p| p.sag_m),
            slope: column(|p| p.slope),
            tension_n: column(|p| p.tension_n),
            midspan_sag_m: state.midspan_sag_m(),
            max_sag_m: max.sag_m,
            max_sag_position_m: max.x_m,
            sag_to_span: max.sag_m / l,
            attachments,
            horizontal_tension_n: state.horizontal_tension_n,
            max_tension_n: state.max_tension().tension_n,
            reactions: ReactionsDoc {
                left: state.reactions[0],
                right: state.reactions[1],
            },
            weight_n: state.total_weight_n,
            unstretched_length_m: state.unstretched_length_m(),
            arc_length_m: state.arc_length_m(),
            axial_rigidity_n: state.section.axial_rigidity_n,
            g_m_s2: g,
            irvine_lambda_squared: closed_form::irvine_lambda_squared(
                m,
                g,
                l,
                h,
                state.section.axial_rigidity_n,
            ),
            bare_conductor: BareConductorDoc {
                parabolic_midspan_sag_m: closed_form::parabolic_sag_m(m, g, l, h),
                catenary_midspan_sag_m: closed_form::catenary_sag_m(m, g, l, h),
            },
            solver: StaticSolverDoc {
                method: "Newton-Raphson on (u, w, theta, unstretched length) with the horizontal tension held, backtracking line search, load stepping",
                load_steps: state.load_steps,
                iterations: state.iterations,
                residual: state.final_residual(),
                history: state.history.clone(),
            },
            mesh: StaticMeshDoc {
                element: state.element.name(),
                elements: choice.mesh.elements(),
                max_element_length_m: choice.mesh.max_element_length(),
                automatic: !choice.fixed_by_model,
            },
            convention: CONVENTION,
            context: StaticContext {
                conductor: [l, h, m, c.flexural_rigidity_nm2],
                ends: [model.left.as_str(), model.right.as_str()],
                min_tension_n: state.min_tension_n(),
            },
        }
    }
}

impl Document for StaticDoc {
    /// The CSV (layout in the module docs).
    fn csv(&self) -> String {
        let mut out = String::from("kind,name,x_m,sag_m,slope,tension_n,position_m,weight_n\n");
        for i in 0..self.x_m.len() {
            writeln!(
                out,
                "station,,{},{},{},{},,",
                fmt_full(self.x_m[i]),
                fmt_full(self.sag_m[i]),
                fmt_full(self.slope[i]),
                fmt_full(self.tension_n[i])
            )
            .unwrap();
        }
        for a in &self.attachments {
            writeln!(
                out,
                "attachment,{},{},{},{},{},{},{}",
                csv_name(&a.name),
                fmt_full(a.horizontal_position_m),
                fmt_full(a.sag_m),
                fmt_full(a.slope),
                fmt_full(a.tension_n),
                fmt_full(a.position_m),
                fmt_full(a.weight_n)
            )
            .unwrap();
        }
        out
    }

    /// The table for reading.
    fn table(&self) -> String {
        let cx = &self.context;
        let [length, h, m, ei] = cx.conductor;
        let mut out = String::new();
        writeln!(out, "{}", self.model).unwrap();
        writeln!(
            out,
            "span {} m, H = {} N (horizontal, held), m = {} kg/m, EI = {} N m², EA = {} N, g = {} m/s², ends {}–{}, {} attachment(s)",
            fmt_sig(length, 6),
            fmt_sig(h, 6),
            fmt_sig(m, 5),
            fmt_sig(ei, 7),
            fmt_sig(self.axial_rigidity_n, 5),
            fmt_sig(self.g_m_s2, 6),
            cx.ends[0],
            cx.ends[1],
            self.attachments.len()
        )
        .unwrap();
        writeln!(
            out,
            "mesh: {} {} frame elements (u, w, θ per node; {}), h ≤ {} m",
            self.mesh.elements,
            self.mesh.element,
            if self.mesh.automatic {
                "automatic"
            } else {
                "fixed by [mesh]"
            },
            fmt_sig(self.mesh.max_element_length_m, 4)
        )
        .unwrap();
        writeln!(
            out,
            "solver: Newton–Raphson with H held, {} load step(s), {} iteration(s), final relative residual {}",
            self.solver.load_steps,
            self.solver.iterations,
            fmt_sig(self.solver.residual, 2)
        )
        .unwrap();
        writeln!(out).unwrap();
        writeln!(
            out,
            "midspan sag {} m; max sag {} m at x = {} m (sag/span {} %)",
            fmt_sig(self.midspan_sag_m, 6),
            fmt_sig(self.max_sag_m, 6),
            fmt_sig(self.max_sag_position_m, 6),
            fmt_sig(100.0 * self.sag_to_span, 4)
        )
        .unwrap();
        writeln!(
            out,
            "bare conductor at this H: parabola m g L²/8H = {} m, catenary = {} m; Irvine λ² = {}",
            fmt_sig(self.bare_conductor.parabolic_midspan_sag_m, 6),
            fmt_sig(self.bare_conductor.catenary_midspan_sag_m, 6),
            fmt_sig(self.irvine_lambda_squared, 6)
        )
        .unwrap();
        writeln!(
            out,
            "weight {} N; unstretched length {} m, arc length {} m; tension {}–{} N",
            fmt_sig(self.weight_n, 6),
            fmt_sig(self.unstretched_length_m, 9),
            fmt_sig(self.arc_length_m, 9),
            fmt_sig(cx.min_tension_n, 7),
            fmt_sig(self.max_tension_n, 7)
        )
        .unwrap();
        for (side, r) in [
            ("left", &self.reactions.left),
            ("right", &self.reactions.right),
        ] {
            writeln!(
                out,
                "{side:>5} support: horizontal {} N, vertical {} N, moment {} N m",
                fmt_sig(r.horizontal_n, 7),
                fmt_sig(r.vertical_n, 7),
                fmt_sig(r.moment_nm, 5)
            )
            .unwrap();
        }
        if !self.attachments.is_empty() {
            writeln!(
                out,
                "\n{:<16} {:>10} {:>12} {:>12} {:>11} {:>12} {:>10}",
                "attachment",
                "position",
                "x [m]",
                "sag [m]",
                "slope [°]",
                "tension [N]",
                "weight [N]"
            )
            .unwrap();
            for a in &self.attachments {
                writeln!(
                    out,
                    "{:<16} {:>10.4} {:>12.6} {:>12.6} {:>11.4} {:>12.3} {:>10}",
                    a.name,
                    a.position_m,
                    a.horizontal_position_m,
                    a.sag_m,
                    a.slope_rad.to_degrees(),
                    a.tension_n,
                    fmt_sig(a.weight_n, 5)
                )
                .unwrap();
            }
        }
        writeln!(
            out,
            "\n{:>10} {:>12} {:>11} {:>12}",
            "x [m]", "sag [m]", "slope [°]", "tension [N]"
        )
        .unwrap();
        for i in 0..self.x_m.len() {
            writeln!(
                out,
                "{:>10.4} {:>12.6} {:>11.4} {:>12.3}",
                self.x_m[i],
                self.sag_m[i],
                self.slope[i].atan().to_degrees(),
                self.tension_n[i]
            )
            .unwrap();
        }
        out
    }
}
