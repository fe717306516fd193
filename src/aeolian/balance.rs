//! The energy balance on one mode shape: the antinode amplitude at which the wind's input
//! equals what the conductor and the devices dissipate.
//!
//! The wind-power and self-damping curves are loop averages measured on standing waves
//! and written in terms of the loop's antinode amplitude. On a finite-element mode whose
//! loops differ (a device, a clamp's boundary layer), each loop i of length Lᵢ whose
//! antinode is aᵢ times the largest one contributes Lᵢ times the curve at aᵢ·y_max:
//!
//! ```text
//! Σᵢ Lᵢ f³D⁴ p(aᵢ y/D)  =  Σᵢ Lᵢ P_self(aᵢ y, f)  +  Σ_d ½ Re Z_d(ω) ω² (φ_d y)²
//! ```
//!
//! with φ_d the mode's displacement at device d over the largest. For a pure sine mode all
//! aᵢ = 1 and ΣLᵢ = L, so the balance is the classical single-mode EBM per unit length,
//! f³D⁴ p(y/D) = P_self(y, f), exactly.
//!
//! The root is the first amplitude, going up from zero, at which the net power turns
//! negative: scanned on a geometric grid of y/D from 10⁻⁶ to [`MAX_Y_OVER_D`] (steps of
//! [`SCAN_RATIO`]), then bisected to round-off. Loops whose relative amplitudes agree to
//! [`MERGE_TOLERANCE`] are evaluated once, at their length-weighted mean amplitude with
//! their lengths summed: the error is of second order in the spread, below 10⁻¹⁰ (the
//! interior loops of a uniform span differ only by the cubic interpolation of the mode,
//! ~10⁻⁶), and it keeps a 200-loop mode cheap. The reported powers are summed over every
//! loop unmerged.

use super::damping::SelfDamping;
use super::wind::WindPower;

/// Largest y/D searched: above it the wind curves are outside any measurement.
pub const MAX_Y_OVER_D: f64 = 2.0;

/// Ratio between successive amplitudes of the scan for the first sign change.
pub const SCAN_RATIO: f64 = 1.25;

/// Relative difference below which two loops' amplitudes are treated as one.
pub const MERGE_TOLERANCE: f64 = 1e-5;

/// One loop of a mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Loop {
    /// Loop length (m).
    pub length_m: f64,
    /// Antinode amplitude over the mode's largest (0–1).
    pub relative_amplitude: f64,
}

/// A dissipating device seen by the mode.
#[derive(Debug, Clone, PartialEq)]
pub struct DeviceTerm {
    /// Label.
    pub name: String,
    /// Conductor displacement at the device over the mode's largest.
    pub relative_amplitude: f64,
    /// Re Z(ω) of the device's translational impedance F/v (N s/m).
    pub resistance_n_s_m: f64,
}

/// A mode as the balance sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeTerms {
    /// Frequency (Hz).
    pub frequency_hz: f64,
    /// Loops, support to support.
    pub loops: Vec<Loop>,
    /// Devices.
    pub devices: Vec<DeviceTerm>,
}

/// The balanced state.
#[derive(Debug, Clone, PartialEq)]
pub struct Balance {
    /// Largest antinode amplitude (m, zero to peak).
    pub y_max_m: f64,
    /// Wind input over the span (W).
    pub wind_power_w: f64,
    /// Self-damping over the span (W).
    pub self_damping_power_w: f64,
    /// Each device's dissipation (W), in [`ModeTerms::devices`] order.
    pub device_power_w: Vec<f64>,
    /// False when some loop's y/D lies outside the wind curve's data.
    pub wind_in_range: bool,
}

/// `loops` with amplitudes within [`MERGE_TOLERANCE`] of a group's first merged into one
/// loop of the summed length at the length-weighted mean amplitude.
fn merged(loops: &[Loop]) -> Vec<Loop> {
    let mut sorted = loops.to_vec();
    sorted.sort_by(|a, b| a.relative_amplitude.total_cmp(&b.relative_amplitude));
    // (first amplitude of the group, Σ L, Σ L·a)
    let mut groups: Vec<(f64, f64, f64)> = Vec::with_capacity(sorted.len());
    for l in sorted {
        let a = l.relative_amplitude;
        match groups.last_mut() {
            Some(g) if a - g.0 <= MERGE_TOLERANCE * a => {
                g.1 += l.length_m;
                g.2 += l.length_m * a;
            }
            _ => groups.push((a, l.length_m, l.length_m * a)),
        }
    }
    groups
        .into_iter()
        .map(|(_, len, la)| Loop {
            length_m: len,
            relative_amplitude: if len > 0.0 { la / len } else { 0.0 },
        })
        .collect()
}

impl ModeTerms {
    /// The three powers (W) at largest antinode amplitude `y` (m), over `loops`.
    fn powers(
        &self,
        loops: &[Loop],
        y: f64,
        wind: &WindPower,
        damping: &SelfDamping,
        d: f64,
    ) -> (f64, f64, f64) {
        let f = self.frequency_hz;
        let (mut pw, mut ps) = (0.0, 0.0);
        for l in loops {
            let yi = l.relative_amplitude * y;
            pw += l.length_m * wind.per_length_w_m(yi, f, d);
            ps += l.length_m * damping.per_length_w_m(yi, f);
        }
        let w2 = (2.0 * std::f64::consts::PI * f).powi(2);
        let pd = self
            .devices
            .iter()
            .map(|t| 0.5 * t.resistance_n_s_m * w2 * (t.relative_amplitude * y).powi(2))
            .sum();
        (pw, ps, pd)
    }

    /// Solves the balance for a conductor of diameter `d_m` (m).
    ///
    /// When the dissipation exceeds the wind input already at y/D = 10⁻⁶ the mode stays at
    /// rest: y_max = 0 and every power 0.
    ///
    /// # Errors
    /// When the net power stays positive up to y/D = [`MAX_Y_OVER_D`].
    pub fn solve(
        &self,
        wind: &WindPower,
        damping: &SelfDamping,
        d_m: f64,
    ) -> Result<Balance, String> {
        let loops = merged(&self.loops);
        let net = |y: f64| {
            let (pw, ps, pd) = self.powers(&loops, y, wind, damping, d_m);
            pw - ps - pd
        };
        let mut lo = 1e-6 * d_m;
        if net(lo) <= 0.0 {
            // the dissipation wins at every amplitude down to y/D = 1e-6: the mode stays
            // at rest (a strongly damped mode, or a curve extended below its data)
            return Ok(Balance {
                y_max_m: 0.0,
                wind_power_w: 0.0,
                self_damping_power_w: 0.0,
                device_power_w: vec![0.0; self.devices.len()],
                wind_in_range: self.loops.iter().all(|_| wind.in_range(0.0)),
            });
        }
        // geometric scan for the first sign change
        let ratio = SCAN_RATIO;
        let mut hi = lo * ratio;
        while net(hi) > 0.0 {
            lo = hi;
            hi *= ratio;
            if hi > MAX_Y_OVER_D * d_m {
                return Err(format!(
                    "at {:.4} Hz the wind input exceeds the damping up to y/D = {MAX_Y_OVER_D}: no balance",
                    self.frequency_hz
                ));
            }
        }
        // bisection to 1e-13 relative: ~40 halvings of the factor-1.25 bracket
        while hi - lo > 1e-13 * hi {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if net(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let y = 0.5 * (lo + hi);
        let (pw, ps, _) = self.powers(&self.loops, y, wind, damping, d_m);
        let w2 = (2.0 * std::f64::consts::PI * self.frequency_hz).powi(2);
        Ok(Balance {
            y_max_m: y,
            wind_power_w: pw,
            self_damping_power_w: ps,
            device_power_w: self
                .devices
                .iter()
                .map(|t| 0.5 * t.resistance_n_s_m * w2 * (t.relative_amplitude * y).powi(2))
                .collect(),
            wind_in_range: self
                .loops
                .iter()
                .all(|l| wind.in_range(l.relative_amplitude * y / d_m)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pure_sine_mode_is_the_classical_ebm_and_powers_balance() {
        let wind = WindPower::Cigre {
            turbulence_intensity: 0.0,
        };
        let damping = SelfDamping::Foti {
            mass_kg_m: 1.571,
            tension_n: 27795.0,
            ei_max_nm2: 2155.0,
            limit_curvature_per_m: 0.0211,
        };
        let d = 0.03105;
        let modal = ModeTerms {
            frequency_hz: 6.44,
            loops: vec![
                Loop {
                    length_m: 10.0,
                    relative_amplitude: 1.0
                };
                7
            ],
            devices: vec![],
        };
        let b = modal.solve(&wind, &damping, d).unwrap();
        // per unit length, the classical balance holds at the root
        let pw = wind.per_length_w_m(b.y_max_m, 6.44, d);
        let ps = damping.per_length_w_m(b.y_max_m, 6.44);
        assert!((pw / ps - 1.0).abs() < 1e-9, "{pw} {ps}");
        assert!((b.wind_power_w / b.self_damping_power_w - 1.0).abs() < 1e-9);
        // the reference sheet's re-derivation: y/D ≈ 0.90 at 1 m/s (6.44 Hz)
        assert!((b.y_max_m / d - 0.90).abs() < 0.01, "{}", b.y_max_m / d);
        // a damper lowers the amplitude and balances with its share
        let mut damped = modal.clone();
        damped.devices.push(DeviceTerm {
            name: "d".into(),
            relative_amplitude: 0.5,
            resistance_n_s_m: 2.0,
        });
        let c = damped.solve(&wind, &damping, d).unwrap();
        assert!(c.y_max_m < b.y_max_m);
        // a damper that outweighs the wind at every amplitude leaves the mode at rest (with
        // a curve that vanishes at zero amplitude; CIGRE's does not)
        let mut heavy = damped.clone();
        heavy.devices[0].resistance_n_s_m = 1e6;
        let rawlins = WindPower::Tabulated(crate::aeolian::wind::RAWLINS_1983);
        let rest = heavy.solve(&rawlins, &damping, d).unwrap();
        assert_eq!(rest.y_max_m, 0.0);
        let total = c.self_damping_power_w + c.device_power_w[0];
        assert!((c.wind_power_w / total - 1.0).abs() < 1e-9);
    }
}
