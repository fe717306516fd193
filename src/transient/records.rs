//! What a run records: probe and device histories, energy bookkeeping, the RMS profile.

use crate::banded::C64;

/// The time history at one probe.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeHistory {
    /// Position (m).
    pub position_m: f64,
    /// Displacement w (m) at each sample.
    pub displacement_m: Vec<f64>,
    /// Velocity ẇ (m/s) at each sample.
    pub velocity_m_s: Vec<f64>,
    /// Acceleration ẅ (m/s²) at each sample.
    pub acceleration_m_s2: Vec<f64>,
    /// RMS displacement over the window (m).
    pub rms_m: f64,
    /// Complex amplitude of the fundamental over the window (m): w ≈ |W| sin(ωt + arg W).
    pub fundamental_m: C64,
}

/// The time history of one attachment.
#[derive(Debug, Clone, PartialEq)]
pub struct DeviceHistory {
    /// Attachment label.
    pub name: String,
    /// True for a device with a motion.
    pub moving: bool,
    /// Position (m) at each sample.
    pub position_m: Vec<f64>,
    /// Conductor displacement under the device (m) at each sample.
    pub conductor_m: Vec<f64>,
    /// Absorber stroke y − w (m) at each sample, for a device with an absorber.
    pub stroke_m: Option<Vec<f64>>,
    /// RMS stroke over the window (m).
    pub rms_stroke_m: Option<f64>,
    /// Largest |stroke| over the window (m).
    pub peak_stroke_m: Option<f64>,
}

/// Energy bookkeeping at each sample (J), from the start of the run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Energy {
    /// Kinetic energy ½vᵀMv (J).
    pub kinetic_j: Vec<f64>,
    /// Strain energy ½uᵀKu, absorber springs included (J).
    pub strain_j: Vec<f64>,
    /// Work of the forces so far, ∫ F·v dt (J).
    pub input_work_j: Vec<f64>,
    /// Energy dissipated so far, ∫ u̇ᵀC u̇ dt (J).
    pub dissipated_j: Vec<f64>,
}

impl Energy {
    /// Input work − dissipation − change of stored energy at each sample (J): zero for an
    /// energy-conserving scheme; numerical dissipation and the drive's work otherwise.
    pub fn residual_j(&self) -> Vec<f64> {
        let e0 = self.kinetic_j.first().copied().unwrap_or(0.0)
            + self.strain_j.first().copied().unwrap_or(0.0);
        (0..self.kinetic_j.len())
            .map(|i| {
                self.input_work_j[i]
                    - self.dissipated_j[i]
                    - (self.kinetic_j[i] + self.strain_j[i] - e0)
            })
            .collect()
    }
}

/// The steady-state profile along the span over the window.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Stations (m).
    pub x_m: Vec<f64>,
    /// RMS displacement at each station (m).
    pub rms_m: Vec<f64>,
    /// Complex amplitude of the fundamental at each station (m), as in the harmonic solve.
    pub fundamental_m: Vec<C64>,
    /// Frequency of the fundamental (Hz).
    pub frequency_hz: f64,
    /// Start and end of the window (s).
    pub window_s: (f64, f64),
}

/// The result of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Time step (s).
    pub dt_s: f64,
    /// Steps taken.
    pub steps: usize,
    /// Sample times (s).
    pub time_s: Vec<f64>,
    /// Each probe.
    pub probes: Vec<ProbeHistory>,
    /// Each attachment, in model order.
    pub devices: Vec<DeviceHistory>,
    /// Energy bookkeeping.
    pub energy: Energy,
    /// The RMS profile.
    pub profile: Profile,
    /// Displacements at the end (m, rad), fixed-system unknowns.
    pub u: Vec<f64>,
    /// Velocities at the end.
    pub v: Vec<f64>,
    /// Accelerations at the end.
    pub a: Vec<f64>,
    /// Number of times a moving device entered a new element.
    pub element_changes: usize,
}
