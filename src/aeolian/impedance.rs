//! Device impedances at the clamp point: Z(ω) = F/v, the force the conductor applies to the
//! device over the conductor's velocity there (N s/m), from each device's own model. A
//! device dissipates ½ Re Z ω² |w(x_d)|² (W) when the conductor moves with amplitude w there.
//!
//! * In-span mass m_r: Z = iωm_r (no dissipation).
//! * Suspended absorber (mass m, spring k, dashpot c): the dynamic stiffness
//!   S = −ω²m (k + iωc)/(k + iωc − ω²m), Z = S/(iω).
//! * **Stockbridge damper** (the two-arm model of Wagner et al. 1973 and Diana et al. 2003):
//!   a clamp of mass m_c on the conductor and two arms, each a messenger cantilever (length
//!   l, bending stiffness EI_m, hysteretic loss factor η, optional mass per length) carrying
//!   a counterweight (mass m, rotary inertia J about its centre of gravity, c.g. offset e
//!   from the messenger tip towards the clamp). Each arm has two unknowns, the tip's
//!   translation and rotation: four resonances in all. The messenger is one cubic Hermite
//!   beam (its static stiffness is exact; its mass, when given, is the consistent mass) with
//!   EI_m(1 + iη): the hysteretic loss is exact in the frequency domain. Eliminating the
//!   tips leaves the 2×2 dynamic stiffness of the clamp, force and moment against
//!   displacement and rotation, S(ω); the impedance is S/(iω), and the translational Z
//!   its (1, 1) entry. This is the model of the Politecnico di Milano code that pallas-dohl
//!   ships (`stockbridge.impedance`, which returns S, not S/(iω)), written independently.

use crate::banded::C64;
use crate::model::Absorber;

fn c(re: f64, im: f64) -> C64 {
    C64::new(re, im)
}

/// Impedance Z (N s/m) of a rigid in-span mass `mass_kg` plus an optional suspended
/// absorber, at circular frequency `omega` (rad/s).
pub fn attachment_impedance(mass_kg: f64, absorber: Option<&Absorber>, omega: f64) -> C64 {
    let io = c(0.0, omega);
    let mut s = c(-omega * omega * mass_kg, 0.0);
    if let Some(a) = absorber {
        let kc = c(a.stiffness_n_m, omega * a.damping_n_s_m);
        let inertia = c(-omega * omega * a.mass_kg, 0.0);
        s += inertia * kc / (kc + inertia);
    }
    s / io
}

/// One arm of a Stockbridge damper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arm {
    /// Messenger length, clamp to tip (m).
    pub length_m: f64,
    /// Messenger bending stiffness EI_m (N m²).
    pub messenger_ei_nm2: f64,
    /// Messenger hysteretic loss factor η (dimensionless).
    pub loss_factor: f64,
    /// Messenger mass per length (kg/m); 0 for a massless messenger.
    pub messenger_mass_kg_m: f64,
    /// Counterweight mass (kg).
    pub mass_kg: f64,
    /// Counterweight rotary inertia about its centre of gravity (kg m²).
    pub rotary_inertia_kg_m2: f64,
    /// Distance of the counterweight's c.g. from the messenger tip, towards the clamp (m).
    pub cg_offset_m: f64,
}

/// A Stockbridge damper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stockbridge {
    /// Clamp mass (kg), moving with the conductor.
    pub clamp_mass_kg: f64,
    /// The arm pointing towards −x (the left support) and the one towards +x.
    pub arms: [Arm; 2],
}

/// Solves the complex 2×2 system a·x = b.
fn solve2(a: [[C64; 2]; 2], b: [C64; 2]) -> [C64; 2] {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        (b[0] * a[1][1] - a[0][1] * b[1]) / det,
        (a[0][0] * b[1] - a[1][0] * b[0]) / det,
    ]
}

impl Arm {
    /// The arm's real matrices on its local unknowns (base w, base θ, tip w, tip θ), the
    /// one arm model every analysis uses: the messenger's bending stiffness and its mass
    /// (messenger consistent mass plus the counterweight).
    ///
    /// The counterweight's c.g. is at w_tip − e θ_tip, so its kinetic energy is
    /// ½m(ẇ − eθ̇)² + ½Jθ̇². A tip with no rotary inertia at all (massless messenger, J = 0,
    /// e = 0) has a massless rotation: it is condensed statically (exact for a massless
    /// unknown), its row and column left zero and [`ArmMatrices::rotation`] false.
    pub fn matrices(&self) -> ArmMatrices {
        let l = self.length_m;
        let mut k = crate::element::bending_stiffness(l, self.messenger_ei_nm2);
        let mut m = crate::element::mass(l, self.messenger_mass_kg_m);
        let (mc, e, j) = (self.mass_kg, self.cg_offset_m, self.rotary_inertia_kg_m2);
        m[2][2] += mc;
        m[2][3] -= mc * e;
        m[3][2] -= mc * e;
        m[3][3] += mc * e * e + j;
        let rotation = m[3][3] - m[2][3] * m[3][2] / m[2][2] > 0.0;
        if !rotation {
            let kk = k;
            for a in 0..4 {
                for b in 0..4 {
                    k[a][b] = if a == 3 || b == 3 {
                        0.0
                    } else {
                        kk[a][b] - kk[a][3] * kk[3][b] / kk[3][3]
                    };
                }
            }
        }
        ArmMatrices {
            stiffness: k,
            mass: m,
            rotation,
        }
    }

    /// The arm's own modes on a fixed clamp: (λ = ω² in rad²/s², tip shape (w, θ)
    /// normalised to φᵀ M_tt φ = 1), ascending; one mode when the tip rotation is massless.
    pub fn clamped_modes(&self) -> Vec<(f64, [f64; 2])> {
        let a = self.matrices();
        let (k, m) = (a.stiffness, a.mass);
        if !a.rotation {
            return vec![(k[2][2] / m[2][2], [1.0 / m[2][2].sqrt(), 0.0])];
        }
        let kt = [[k[2][2], k[2][3]], [k[3][2], k[3][3]]];
        let mt = [[m[2][2], m[2][3]], [m[3][2], m[3][3]]];
        // det(K − λM) = 0: a λ² + b λ + c = 0, roots without cancellation
        let qa = mt[0][0] * mt[1][1] - mt[0][1] * mt[1][0];
        let qb = -(kt[0][0] * mt[1][1] + kt[1][1] * mt[0][0]
            - kt[0][1] * mt[1][0]
            - kt[1][0] * mt[0][1]);
        let qc = kt[0][0] * kt[1][1] - kt[0][1] * kt[1][0];
        let disc = (qb * qb - 4.0 * qa * qc).max(0.0).sqrt();
        let q = -0.5 * (qb - disc);
        let mut lams = [qc / q, q / qa];
        lams.sort_by(f64::total_cmp);
        lams.iter()
            .map(|&lam| {
                let r = [
                    [kt[0][0] - lam * mt[0][0], kt[0][1] - lam * mt[0][1]],
                    [kt[1][0] - lam * mt[1][0], kt[1][1] - lam * mt[1][1]],
                ];
                // the null vector of the singular 2×2, from its larger row
                let phi = if r[0][0].hypot(r[0][1]) >= r[1][0].hypot(r[1][1]) {
                    [r[0][1], -r[0][0]]
                } else {
                    [r[1][1], -r[1][0]]
                };
                let norm = (phi[0] * (mt[0][0] * phi[0] + mt[0][1] * phi[1])
                    + phi[1] * (mt[1][0] * phi[0] + mt[1][1] * phi[1]))
                    .sqrt();
                (lam, [phi[0] / norm, phi[1] / norm])
            })
            .collect()
    }

    /// The equivalent viscous damping of the messenger's hysteretic loss on the arm's
    /// local unknowns (N s/m …), for the time domain:
    ///
    /// ```text
    /// C = Σ_i (η / ω_i³) (K φ̃_i)(K φ̃_i)ᵀ,    φ̃_i = (0, 0, φ_i)
    /// ```
    ///
    /// over the arm's own modes on a fixed clamp (ω_i, φ_i M-normalised). In mode i it is
    /// the modal dashpot η ω_i, so iωC equals the hysteretic iηK exactly at each of the
    /// arm's own resonances (c = η k/ω there), where the damper works; away from them the
    /// viscous force grows with ω while the hysteretic one does not. C has the null space
    /// of K: the arm's rigid motion with the clamp is not damped.
    pub fn equivalent_damping(&self) -> [[f64; 4]; 4] {
        let k = self.matrices().stiffness;
        let mut c = [[0.0; 4]; 4];
        for (lam, phi) in self.clamped_modes() {
            let omega = lam.sqrt();
            let kp: Vec<f64> = (0..4)
                .map(|a| k[a][2] * phi[0] + k[a][3] * phi[1])
                .collect();
            let d = self.loss_factor / (omega * omega * omega);
            for a in 0..4 {
                for b in 0..4 {
                    c[a][b] += d * kp[a] * kp[b];
                }
            }
        }
        c
    }

    /// Element matrices (local order base w, base θ, tip w, tip θ) of the messenger with
    /// EI(1 + iη) minus ω² times the mass (messenger consistent mass and counterweight).
    fn dynamic_matrix(&self, omega: f64) -> [[C64; 4]; 4] {
        let ArmMatrices {
            stiffness: kb,
            mass: mm,
            rotation,
        } = self.matrices();
        let w2 = omega * omega;
        let mut a = [[C64::default(); 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                a[i][j] = c(kb[i][j] - w2 * mm[i][j], self.loss_factor * kb[i][j]);
            }
        }
        if !rotation {
            // the condensed rotation: a unit placeholder pivot, uncoupled
            a[3][3] = c(1.0, 0.0);
        }
        a
    }

    /// The arm's 2×2 dynamic stiffness at its root (force, moment vs base w, θ), in the
    /// arm's own frame (base at the clamp, tip towards +s).
    pub fn root_stiffness(&self, omega: f64) -> [[C64; 2]; 2] {
        let a = self.dynamic_matrix(omega);
        let att = [[a[2][2], a[2][3]], [a[3][2], a[3][3]]];
        let mut s = [[C64::default(); 2]; 2];
        for col in 0..2 {
            // tip response to a unit base motion in `col`: A_tt q = −A_tb e_col
            let q = solve2(att, [-a[2][col], -a[3][col]]);
            for row in 0..2 {
                s[row][col] = a[row][col] + a[row][2] * q[0] + a[row][3] * q[1];
            }
        }
        s
    }

    /// Undamped natural frequencies (Hz) of the arm on a fixed clamp, ascending; the
    /// second is infinite for a tip without rotary inertia.
    pub fn resonances_hz(&self) -> [f64; 2] {
        let f = |lam: f64| lam.max(0.0).sqrt() / (2.0 * std::f64::consts::PI);
        let modes = self.clamped_modes();
        [
            f(modes[0].0),
            modes.get(1).map_or(f64::INFINITY, |m| f(m.0)),
        ]
    }
}

/// The real matrices of one arm on its local unknowns (base w, base θ, tip w, tip θ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmMatrices {
    /// Messenger bending stiffness (N/m …).
    pub stiffness: [[f64; 4]; 4],
    /// Messenger consistent mass plus the counterweight (kg …).
    pub mass: [[f64; 4]; 4],
    /// False when the tip's rotation carries no inertia and was condensed out (its row and
    /// column are zero).
    pub rotation: bool,
}

impl Stockbridge {
    /// Total mass (kg): clamp, messengers and counterweights.
    pub fn mass_kg(&self) -> f64 {
        self.clamp_mass_kg
            + self
                .arms
                .iter()
                .map(|a| a.mass_kg + a.messenger_mass_kg_m * a.length_m)
                .sum::<f64>()
    }

    /// The clamp's 2×2 dynamic stiffness S(ω): [F, M] = S [w, θ] at the conductor (N/m,
    /// N, N m/rad), θ the conductor's slope, x to the right.
    pub fn dynamic_stiffness(&self, omega: f64) -> [[C64; 2]; 2] {
        let mut s = [[C64::default(); 2]; 2];
        s[0][0] = c(-omega * omega * self.clamp_mass_kg, 0.0);
        for (arm, dir) in self.arms.iter().zip([-1.0, 1.0]) {
            // an arm pointing along −x sees the rotation with the opposite sign
            let r = arm.root_stiffness(omega);
            let sign = [1.0, dir];
            for i in 0..2 {
                for j in 0..2 {
                    s[i][j] += r[i][j].scale(sign[i] * sign[j]);
                }
            }
        }
        s
    }

    /// The 2×2 impedance S(ω)/(iω) (force and moment against velocity and rotation rate).
    pub fn impedance_matrix(&self, omega: f64) -> [[C64; 2]; 2] {
        let s = self.dynamic_stiffness(omega);
        let io = c(0.0, omega);
        [[s[0][0] / io, s[0][1] / io], [s[1][0] / io, s[1][1] / io]]
    }

    /// Translational impedance Z = F/v (N s/m) with the clamp's rotation free of moment
    /// neglected (the conductor's slope at the clamp taken as zero: a rotation-free clamp
    /// point, as the test lab's shaker imposes).
    pub fn impedance(&self, omega: f64) -> C64 {
        self.impedance_matrix(omega)[0][0]
    }

    /// The four undamped resonances (Hz) of the arms on a fixed clamp, ascending.
    pub fn resonances_hz(&self) -> [f64; 4] {
        let [a, b] = self.arms[0].resonances_hz();
        let [c2, d] = self.arms[1].resonances_hz();
        let mut r = [a, b, c2, d];
        r.sort_by(f64::total_cmp);
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absorber_power_is_the_dashpot_power_of_the_base_excited_oscillator() {
        let a = Absorber {
            mass_kg: 0.3,
            stiffness_n_m: 1200.0,
            damping_n_s_m: 0.8,
        };
        let w = 2.0 * std::f64::consts::PI * 9.0;
        let z = attachment_impedance(0.4, Some(&a), w);
        // y/u = (k + iωc)/(k + iωc − ω²m); dashpot power ½ c ω² |y − u|² for |u| = 1
        let kc = c(a.stiffness_n_m, w * a.damping_n_s_m);
        let y = kc / (kc - c(w * w * a.mass_kg, 0.0));
        let rel = (y - c(1.0, 0.0)).abs();
        let p_dashpot = 0.5 * a.damping_n_s_m * w * w * rel * rel;
        let p_z = 0.5 * z.re * w * w;
        assert!((p_z / p_dashpot - 1.0).abs() < 1e-12);
        // a rigid mass alone dissipates nothing
        assert_eq!(attachment_impedance(1.0, None, w).re, 0.0);
    }

    #[test]
    fn a_massless_arm_with_a_point_tip_mass_has_the_cantilever_resonance() {
        let arm = Arm {
            length_m: 0.15,
            messenger_ei_nm2: 5.0,
            loss_factor: 0.0,
            messenger_mass_kg_m: 0.0,
            mass_kg: 0.8,
            rotary_inertia_kg_m2: 0.0,
            cg_offset_m: 0.0,
        };
        // one resonance √(3EI/(m l³))/2π; the rotation carries no inertia (second → ∞)
        let want = (3.0 * 5.0 / (0.8 * 0.15f64.powi(3))).sqrt() / (2.0 * std::f64::consts::PI);
        let r = arm.resonances_hz();
        assert!((r[0] / want - 1.0).abs() < 1e-12, "{r:?} {want}");
    }
}
