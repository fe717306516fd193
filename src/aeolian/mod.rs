//! Aeolian severity: how hard the wind shakes the span, what that does at the clamps, and
//! how long the conductor lasts, bare, with Stockbridge dampers and with the robot.
//!
//! At each wind speed V the vortices lock on to the natural frequency nearest the Strouhal
//! frequency S·V/D. The energy balance ([`balance`]) on that finite-element mode, with the
//! wind-power curve ([`wind`]) and self-damping law ([`damping`]) applied loop by loop and
//! each device's dissipation from its impedance ([`impedance`]), gives the largest antinode
//! amplitude; the mode's curvature and Y_b at the clamps give the bending strain and the
//! Poffenberger–Swart stress ([`clamp`]); the safe border line and Miner's rule over a
//! Weibull wind give the damage per year and the life ([`fatigue`]). [`severity`] runs it
//! for each device configuration.
//!
//! Stockbridge dampers enter the balance through their exact frequency-domain impedance at
//! the mode's amplitude under them. Their arms are unknowns of the finite-element system
//! (`modes`, `harmonic`, `transient`), and each arm resonance is a mode of its own there,
//! with more of its kinetic energy in the arm tips than any conductor mode nearby (studies flag it,
//! [`crate::study::absorber_modes`]). Such a mode is never a locked-in mode: the vortices
//! lock on to the conductor's motion, and a damper's resonance shows in the balance as the
//! peak of its impedance on the conductor mode nearest S·V/D, which is where its
//! dissipation comes from. So the balance takes the mode shapes of the span without the
//! dampers (every mode a conductor mode; their mass loading is left out of the shape, as in
//! the classical EBM). The absorber and the robot are in the system, so their effect on the
//! mode shape is included.
//!
//! A model with `[gravity]` runs on the in-plane modes about the sagged static state
//! (through the same discretisation as `modes`): w is the vertical motion the wind drives,
//! the conductor's longitudinal modes (over half their kinetic energy axial) are no lock-in
//! candidates, and the clamp curvature is read from the support element's own sagged
//! tangent. The sagged severity tends to the taut one as g², the order at which the sag
//! changes the tension along the span (tests/aeolian.rs).

pub mod balance;
pub mod chart;
pub mod clamp;
pub mod damping;
pub mod fatigue;
pub mod impedance;
pub mod severity;
pub mod wind;

use damping::SelfDamping;
use fatigue::{FatigueClass, Weibull};
use wind::WindPower;

/// One device configuration of the severity comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigurationKind {
    /// No devices at all.
    Bare,
    /// The Stockbridge dampers only.
    Dampers,
    /// The other attachments (the robot) where the file puts them, no dampers.
    Robot,
    /// The robot moved, at each wind speed, to the antinode of the locked-in mode nearest
    /// its parked position, the modes re-solved with it there.
    RobotAtAntinode,
}

impl ConfigurationKind {
    /// Spelling in model files and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            ConfigurationKind::Bare => "bare",
            ConfigurationKind::Dampers => "dampers",
            ConfigurationKind::Robot => "robot",
            ConfigurationKind::RobotAtAntinode => "robot-at-antinode",
        }
    }

    /// The kind spelled `s`.
    pub fn parse(s: &str) -> Option<Self> {
        [
            ConfigurationKind::Bare,
            ConfigurationKind::Dampers,
            ConfigurationKind::Robot,
            ConfigurationKind::RobotAtAntinode,
        ]
        .into_iter()
        .find(|k| k.as_str() == s)
    }
}

/// A Stockbridge damper on the span (`[[attachments]]` with `stockbridge = { … }`).
#[derive(Debug, Clone, PartialEq)]
pub struct StockbridgeDevice {
    /// Label.
    pub name: String,
    /// Clamp position from the left support (m).
    pub position_m: f64,
    /// The damper.
    pub damper: impedance::Stockbridge,
}

/// The `[aeolian]` table, resolved against the conductor.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Lowest wind speed (m/s).
    pub wind_from_m_s: f64,
    /// Highest wind speed (m/s).
    pub wind_to_m_s: f64,
    /// Wind speed step (m/s).
    pub wind_step_m_s: f64,
    /// Strouhal number S (f = S·V/D).
    pub strouhal: f64,
    /// Wind-power curve.
    pub wind: WindPower,
    /// Self-damping law.
    pub damping: SelfDamping,
    /// Safe border line class.
    pub fatigue_class: FatigueClass,
    /// Outer-layer wire diameter (m).
    pub outer_wire_diameter_m: f64,
    /// Outer-layer wire modulus (Pa).
    pub outer_wire_modulus_pa: f64,
    /// Distance x_b of the Y_b measurement from the clamp (m).
    pub clamp_distance_m: f64,
    /// Site wind distribution for the life, when given.
    pub weibull: Option<Weibull>,
    /// Configurations to compare, in order.
    pub configurations: Vec<ConfigurationKind>,
    /// Index (in `Model::attachments`) of the robot, for the robot configurations.
    pub robot: Option<usize>,
}

impl Settings {
    /// The wind speeds from, from + step, … ≤ to (m/s).
    pub fn wind_speeds(&self) -> Vec<f64> {
        let n = ((self.wind_to_m_s - self.wind_from_m_s) / self.wind_step_m_s * (1.0 + 1e-12))
            .floor() as usize;
        (0..=n)
            .map(|i| self.wind_from_m_s + i as f64 * self.wind_step_m_s)
            .collect()
    }
}
