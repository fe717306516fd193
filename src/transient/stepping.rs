//! The time loop: one effective solve per step, the moving devices condensed into it, and
//! the records and energy sums updated as it goes.

use super::movers::{add_outer, woodbury, Mover, MoverState};
use super::sweeps::{self, Padded, State};
use super::{DeviceHistory, Energy, ProbeHistory, Profile, RobotUpdate, Run, Transient};
use crate::banded::{BandLdl, BandMatrix, Scalar, C64};
use crate::error::SolveError;
use std::f64::consts::PI;

impl Transient {
    /// Runs from rest (u = v = 0 and every absorber at rest).
    ///
    /// # Errors
    /// A [`SolveError`] if a re-factored effective matrix breaks down.
    pub fn run(&self) -> Result<Run, SolveError> {
        let n = self.sys.len();
        self.run_from(&vec![0.0; n], &vec![0.0; n])
    }

    /// Runs from the displacements `u0` and velocities `v0` of the fixed system's unknowns;
    /// moving absorbers start with the conductor under them (zero stroke, zero relative
    /// velocity), and the initial accelerations satisfy the equation of motion.
    ///
    /// # Errors
    /// As [`Transient::run`].
    pub fn run_from(&self, u0: &[f64], v0: &[f64]) -> Result<Run, SolveError> {
        let n = self.sys.len();
        assert_eq!(u0.len(), n);
        assert_eq!(v0.len(), n);
        let coef = self.coef;
        let dt = self.plan.dt_s;
        let steps = self.plan.steps;
        let every = self.plan.every;
        let mut u = u0.to_vec();
        let mut v = v0.to_vec();
        let mut p = vec![0.0; n];
        let mut q = vec![0.0; n];
        let mut tmp = vec![0.0; n];
        let mut rhs = vec![0.0; n];
        let mut delta = vec![0.0; n];
        // the predictors multiplied by M and C, and the step's mean velocity, padded for
        // the products by diagonals
        let band = self.m_diagonals.half_bandwidth();
        let mut pred_p = Padded::zeros(n, band);
        let mut pred_q = Padded::zeros(n, band);
        let mut mean_v = Padded::zeros(n, band);
        let position = |m: &Mover, t: f64| m.motion.position_at(t, m.rest_m);
        let mut movers: Vec<MoverState> = self
            .movers
            .iter()
            .map(|m| {
                let pc = self.sys.coupling_at(position(m, 0.0));
                MoverState {
                    y: pc.displacement(&u),
                    yd: pc.displacement(&v),
                    ydd: 0.0,
                    pc,
                    z: Default::default(),
                    zdofs: [None; crate::element::LOCAL],
                    g: 0.0,
                    s: 0.0,
                    d: 0.0,
                    ry: 0.0,
                }
            })
            .collect();
        // initial accelerations: (M + Σ m_i N Nᵀ) a = f(0) − C v − K u
        let mut a = {
            let pattern = self.sys.k.pattern().clone();
            let mut mm = BandMatrix::from_terms(&pattern, &[(&self.sys.m, 1.0)]);
            for (m, s) in self.movers.iter().zip(&movers) {
                add_outer(&mut mm, &s.pc, m.mass_kg);
            }
            let mut f0 = vec![0.0; n];
            self.k.mul_vec(&u, &mut p);
            self.c.mul_vec(&v, &mut q);
            for i in 0..n {
                f0[i] = -p[i] - q[i];
            }
            for l in &self.loads {
                l.coupling.add_force(&mut f0, l.at(0.0));
            }
            let any = f0.iter().any(|x| *x != 0.0);
            if any {
                let f = BandLdl::factor(mm)
                    .map_err(|b| SolveError::breakdown(b, "the mass matrix is singular"))?;
                f.solve_in_place(&mut f0);
            }
            f0
        };
        let mut work = self.k_eff.clone();
        let mut work_ldl = self.ldl.clone();
        let k_dev = movers.len();
        let mut cap = vec![0.0; k_dev * k_dev];
        let mut hv = vec![0.0; k_dev];
        let mut element_changes = 0usize;
        if self.robot_update == RobotUpdate::Woodbury {
            for s in &mut movers {
                self.refresh_z(s);
            }
        }

        // recording
        let samples = steps / every + 1;
        let mut time_s = Vec::with_capacity(samples);
        let mut probes: Vec<ProbeHistory> = self
            .probes
            .iter()
            .map(|pc| ProbeHistory {
                position_m: pc.x_m,
                displacement_m: Vec::with_capacity(samples),
                velocity_m_s: Vec::with_capacity(samples),
                acceleration_m_s2: Vec::with_capacity(samples),
                rms_m: 0.0,
                fundamental_m: C64::zero(),
            })
            .collect();
        let mut devices: Vec<DeviceHistory> = self
            .names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let moving = self.movers.iter().any(|m| m.index == i);
                let has_absorber = self.absorbers.iter().any(|f| f.index == i)
                    || self
                        .movers
                        .iter()
                        .any(|m| m.index == i && m.absorber.is_some());
                DeviceHistory {
                    name: name.clone(),
                    moving,
                    position_m: Vec::with_capacity(samples),
                    conductor_m: Vec::with_capacity(samples),
                    stroke_m: has_absorber.then(|| Vec::with_capacity(samples)),
                    rms_stroke_m: has_absorber.then_some(0.0),
                    peak_stroke_m: has_absorber.then_some(0.0),
                }
            })
            .collect();
        let mut energy = Energy {
            kinetic_j: Vec::with_capacity(samples),
            strain_j: Vec::with_capacity(samples),
            input_work_j: Vec::with_capacity(samples),
            dissipated_j: Vec::with_capacity(samples),
        };
        let (mut work_in, mut dissipated) = (0.0, 0.0);
        let window_start = steps - self.plan.window_steps;
        let omega_rms = 2.0 * PI * self.plan.rms_frequency_hz;
        let mut st_sq = vec![0.0; self.stations.len()];
        let mut st_f = vec![C64::zero(); self.stations.len()];
        let mut pr_sq = vec![0.0; self.probes.len()];
        let mut pr_f = vec![C64::zero(); self.probes.len()];
        let mut stroke_sq = vec![0.0; self.names.len()];
        let mut stroke_peak = vec![0.0f64; self.names.len()];

        let mut record = |t: f64,
                          u: &[f64],
                          v: &[f64],
                          a: &[f64],
                          movers: &[MoverState],
                          work_in: f64,
                          dissipated: f64,
                          scratch: &mut [f64]| {
            time_s.push(t);
            for (h, pc) in probes.iter_mut().zip(&self.probes) {
                h.displacement_m.push(pc.displacement(u));
                h.velocity_m_s.push(pc.displacement(v));
                h.acceleration_m_s2.push(pc.displacement(a));
            }
            for (k, &i) in self.fixed_index.iter().enumerate() {
                let pc = &self.sys.attachments[k];
                let wv = pc.displacement(u);
                devices[i].position_m.push(pc.x_m);
                devices[i].conductor_m.push(wv);
                if let (Some(s), Some(dof)) = (&mut devices[i].stroke_m, self.sys.dofs.absorber[k])
                {
                    s.push(u[dof] - wv);
                }
            }
            let mut kin = 0.0;
            let mut strain = 0.0;
            for (m, s) in self.movers.iter().zip(movers) {
                let d = &mut devices[m.index];
                let wv = s.pc.displacement(u);
                let wd = s.pc.displacement(v);
                d.position_m.push(s.pc.x_m);
                d.conductor_m.push(wv);
                kin += 0.5 * m.mass_kg * wd * wd;
                if let (Some(st), Some(ab)) = (&mut d.stroke_m, &m.absorber) {
                    st.push(s.y - wv);
                    kin += 0.5 * ab.mass_kg * s.yd * s.yd;
                    strain += 0.5 * ab.stiffness_n_m * (s.y - wv).powi(2);
                }
            }
            self.m.mul_vec(v, scratch);
            kin += 0.5
                * v.iter()
                    .zip(scratch.iter())
                    .map(|(x, y)| x * y)
                    .sum::<f64>();
            strain += 0.5 * self.sys.stiffness_energy(u);
            energy.kinetic_j.push(kin);
            energy.strain_j.push(strain);
            energy.input_work_j.push(work_in);
            energy.dissipated_j.push(dissipated);
        };
        record(0.0, &u, &v, &a, &movers, 0.0, 0.0, &mut p);
        sweeps::predictors(&coef, &u, &v, &a, &mut pred_p, &mut pred_q);
        // each force at the start and the end of the step (N)
        let mut forces: Vec<(f64, f64)> = self.loads.iter().map(|l| (0.0, l.at(0.0))).collect();

        let bar = crate::progress::start("transient", "steps", steps);
        for step in 1..=steps {
            bar.inc(1);
            let t1 = step as f64 * dt;
            // the fixed right-hand side: M P + C Q − α_f K u (P and Q from the last update)
            sweeps::product_pair(
                &self.m_diagonals,
                &pred_p,
                &self.c_diagonals,
                &pred_q,
                &mut rhs,
            );
            let af = coef.alpha_f;
            if af != 0.0 {
                self.k.mul_vec(&u, &mut tmp);
                rhs.iter_mut().zip(&tmp).for_each(|(x, y)| *x -= af * y);
            }
            for (l, (f0, f1)) in self.loads.iter().zip(forces.iter_mut()) {
                *f0 = *f1;
                *f1 = l.at(t1);
                l.coupling.add_force(&mut rhs, (1.0 - af) * *f1 + af * *f0);
            }
            // moving devices: coupling at t_{n+1}, condensed contributions
            for (m, s) in self.movers.iter().zip(movers.iter_mut()) {
                let x = position(m, t1);
                if x != s.pc.x_m {
                    let pc = self.sys.coupling_at(x);
                    let changed = pc.element != s.pc.element;
                    s.pc = pc;
                    if changed {
                        element_changes += 1;
                        if self.robot_update == RobotUpdate::Woodbury {
                            self.refresh_z(s);
                        }
                    }
                }
                let wv = s.pc.displacement(&u);
                let wd = s.pc.displacement(&v);
                let wa = s.pc.displacement(&a);
                let mut rho = coef.inertia(m.mass_kg, wv, wd, wa);
                let mut g = m.mass_kg * coef.mass;
                if let Some(ab) = &m.absorber {
                    let (k, c, md) = (ab.stiffness_n_m, ab.damping_n_s_m, ab.mass_kg);
                    let link = coef.link(c, k, wv - s.y, wd - s.yd, wa - s.ydd);
                    rho += link;
                    let sl = coef.stiffness * k + coef.damping * c;
                    let d = md * coef.mass + sl;
                    let ry = coef.inertia(md, s.y, s.yd, s.ydd) - link;
                    rho += sl * ry / d;
                    g += sl * md * coef.mass / d;
                    s.s = sl;
                    s.d = d;
                    s.ry = ry;
                }
                s.g = g;
                s.pc.add_force(&mut rhs, rho);
            }
            // solve (K* + Σ g N Nᵀ) u_{n+1} = rhs
            if movers.is_empty() {
                self.blocked.solve_in_place(&mut rhs);
            } else {
                match self.robot_update {
                    RobotUpdate::Refactor => {
                        work.copy_from(&self.k_eff);
                        for s in &movers {
                            add_outer(&mut work, &s.pc, s.g);
                        }
                        work_ldl.refactor(&work).map_err(|e| {
                            SolveError::breakdown(e, format!(
                                "the effective matrix broke down at t = {t1} s (relative pivot {:.1e})",
                                e.relative_pivot
                            ))
                        })?;
                        work_ldl.solve_in_place(&mut rhs);
                    }
                    RobotUpdate::Woodbury => {
                        self.blocked.solve_in_place(&mut rhs);
                        woodbury(&movers, &mut rhs, &mut cap, &mut hv);
                    }
                }
            }
            // update, and the energy sums
            let mut dw = 0.0;
            sweeps::advance(
                &coef,
                &rhs,
                State {
                    u: &mut u,
                    v: &mut v,
                    a: &mut a,
                    delta: &mut delta,
                    mean_v: &mut mean_v,
                    p: &mut pred_p,
                    q: &mut pred_q,
                },
            );
            for (l, (f0, f1)) in self.loads.iter().zip(&forces) {
                dw += 0.5 * (f0 + f1) * l.coupling.displacement(&delta);
            }
            // the work of the dashpots over the step: Δuᵀ C v̄
            let mut dd = sweeps::quadratic(&self.c_diagonals, &delta, &mean_v, &mut tmp);
            for (m, s) in self.movers.iter().zip(movers.iter_mut()) {
                if let Some(ab) = &m.absorber {
                    let wv = s.pc.displacement(&u);
                    let y1 = (s.ry + s.s * wv) / s.d;
                    let dy = y1 - s.y;
                    let (yd1, ydd1) = coef.advance(dy, s.yd, s.ydd);
                    let dz = dy - s.pc.displacement(&delta);
                    let zd = 0.5 * (s.yd + yd1) - s.pc.displacement(mean_v.values());
                    dd += ab.damping_n_s_m * dz * zd;
                    s.y = y1;
                    s.yd = yd1;
                    s.ydd = ydd1;
                }
            }
            work_in += dw;
            dissipated += dd;
            // the window
            if step > window_start {
                let (sn, cs) = (omega_rms * t1).sin_cos();
                let ph = C64::new(sn, cs);
                for (k, pc) in self.stations.iter().enumerate() {
                    let wv = pc.displacement(&u);
                    st_sq[k] += wv * wv;
                    st_f[k] += ph.scale(wv);
                }
                for (k, pc) in self.probes.iter().enumerate() {
                    let wv = pc.displacement(&u);
                    pr_sq[k] += wv * wv;
                    pr_f[k] += ph.scale(wv);
                }
                for fa in &self.absorbers {
                    let z = u[fa.dof] - fa.coupling.displacement(&u);
                    stroke_sq[fa.index] += z * z;
                    stroke_peak[fa.index] = stroke_peak[fa.index].max(z.abs());
                }
                for (m, s) in self.movers.iter().zip(&movers) {
                    if m.absorber.is_some() {
                        let z = s.y - s.pc.displacement(&u);
                        stroke_sq[m.index] += z * z;
                        stroke_peak[m.index] = stroke_peak[m.index].max(z.abs());
                    }
                }
            }
            if step % every == 0 {
                record(t1, &u, &v, &a, &movers, work_in, dissipated, &mut p);
            }
        }
        let nw = self.plan.window_steps as f64;
        for (k, h) in probes.iter_mut().enumerate() {
            h.rms_m = (pr_sq[k] / nw).sqrt();
            h.fundamental_m = pr_f[k].scale(2.0 / nw);
        }
        for (i, d) in devices.iter_mut().enumerate() {
            if d.stroke_m.is_some() {
                d.rms_stroke_m = Some((stroke_sq[i] / nw).sqrt());
                d.peak_stroke_m = Some(stroke_peak[i]);
            }
        }
        let profile = Profile {
            x_m: self.stations.iter().map(|pc| pc.x_m).collect(),
            rms_m: st_sq.iter().map(|s| (s / nw).sqrt()).collect(),
            fundamental_m: st_f.iter().map(|f| f.scale(2.0 / nw)).collect(),
            frequency_hz: self.plan.rms_frequency_hz,
            window_s: (window_start as f64 * dt, steps as f64 * dt),
        };
        Ok(Run {
            dt_s: dt,
            steps,
            time_s,
            probes,
            devices,
            energy,
            profile,
            u,
            v,
            a,
            element_changes,
        })
    }
}
