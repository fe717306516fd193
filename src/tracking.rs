//! The robot's antinode search, simulated.
//!
//! The robot rides the conductor and, at each stop, measures its own vertical acceleration
//! with an on-board accelerometer; a strategy decides from those readings where to go next.
//! Here every stop is a new steady-state solve of the span *with the robot at that
//! position* (the robot's mass and absorber change the mode it is looking for), and the
//! reading is what the real sensor would report:
//!
//! ```text
//! a(t_k) = ω² |w(x_r)| sin(ω t_k + φ₀) + noise,   t_k = k / rate,  k = 0 … N−1
//! reading = clip to ±range, quantise to the sensor's resolution,  G_RMS = √(mean a²)
//! ```
//!
//! with a random phase φ₀ and Gaussian noise from a seeded generator (so a run is
//! reproducible for a seed). Time is spent moving (at the robot's speed), settling after each
//! move, and sampling.
//!
//! Strategies ([`Strategy`]):
//! - [`HillClimb`]: the seed's local search (thesis §3.3): sample, step, compare with the
//!   previous reading ± a margin; keep going while it rises, reverse when it falls, stop when
//!   the change is within the margin.
//! - [`Scan`]: the seed's proposed alternative (§4.2): traverse a region in fixed steps,
//!   return to the best stop and verify it by resampling.
//! - [`Parabolic`]: ours: climb with the fixed step until the reading falls (the maximum is
//!   then bracketed by the last three stops), move to the vertex of the parabola through
//!   those three readings, and repeat with half the step until the step is below a
//!   resolution; the parabola makes use of readings the hill-climb discards.
//!
//! Every strategy is confined to the span less a clearance at each tower.

use crate::error::{Error, InputError};
use crate::fe::{self, System};
use crate::harmonic::{self, Harmonic};
use crate::model::Model;

/// The accelerometer and its sampling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensor {
    /// Samples per reading (thesis: 200).
    pub samples: usize,
    /// Sample rate (Hz) (MMA8451: up to 800 Hz).
    pub rate_hz: f64,
    /// Full-scale range (m/s²) (±8 g).
    pub range_m_s2: f64,
    /// Resolution (bits over the full ±range) (MMA8451: 14).
    pub bits: u32,
    /// Standard deviation of additive Gaussian noise per sample (m/s²).
    pub noise_m_s2: f64,
}

impl Default for Sensor {
    fn default() -> Self {
        Self {
            samples: 200,
            rate_hz: 800.0,
            range_m_s2: 8.0 * 9.80665,
            bits: 14,
            noise_m_s2: 0.0,
        }
    }
}

impl Sensor {
    /// Time one reading takes (s).
    pub fn sampling_time_s(&self) -> f64 {
        self.samples as f64 / self.rate_hz
    }
}

/// How the robot moves between stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// Travel speed (m/s): the thesis's 8.75 cm in 3 s at 30 rpm is 0.0292 m/s.
    pub speed_m_s: f64,
    /// Wait after each move for the transient to settle (s) (thesis: 2–3 s).
    pub settle_s: f64,
    /// Closest approach to either tower (m).
    pub clearance_m: f64,
}

impl Default for Drive {
    fn default() -> Self {
        Self {
            speed_m_s: 0.0875 / 3.0,
            settle_s: 2.5,
            clearance_m: 0.1,
        }
    }
}

/// Deterministic generator (xorshift64*) with Gaussian draws by Box–Muller.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Standard normal.
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// The span with its robot and shaker, able to say how the robot's own acceleration
/// responds to where it sits.
#[derive(Debug, Clone)]
pub struct Rig {
    model: Model,
    robot: usize,
    frequency_hz: f64,
    /// Lowest and highest position the robot may take (m).
    pub bounds_m: (f64, f64),
}

impl Rig {
    /// The rig of `model`, whose attachment `robot` is the robot, driven by the model's
    /// forces at `frequency_hz` (Hz). The mesh is fixed once for all positions.
    pub fn new(
        model: &Model,
        robot: usize,
        frequency_hz: f64,
        drive: &Drive,
    ) -> Result<Rig, Error> {
        harmonic::require_forces(model)?;
        if robot >= model.attachments.len() {
            return Err(no_robot_error(model));
        }
        let mut model = model.clone();
        if model.mesh.elements.is_none() {
            let choice = harmonic::mesh_for(&model, frequency_hz);
            choice.require_resolved(&model)?;
            model.mesh.elements = Some(choice.mesh.elements());
        }
        let l = model.conductor.length_m;
        let c = drive.clearance_m.clamp(1e-6 * l, 0.25 * l);
        Ok(Rig {
            model,
            robot,
            frequency_hz,
            bounds_m: (c, l - c),
        })
    }

    /// Excitation frequency (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.frequency_hz
    }

    /// The model with the robot at `x` (m).
    pub fn model_at(&self, x: f64) -> Model {
        let mut m = self.model.clone();
        m.attachments[self.robot].position_m = x;
        m
    }

    fn solve_at(&self, x: f64) -> Result<(System, Vec<crate::banded::C64>), Error> {
        let m = self.model_at(x);
        // the element count is fixed in the rig's model: the mesh only moves its nodes to
        // the robot
        let sys = fe::discretise(&m, harmonic::mesh_for(&m, self.frequency_hz).mesh)?;
        let h = Harmonic::new(&m, &sys)?;
        let u = h.solve(self.frequency_hz)?;
        Ok((sys, u))
    }

    /// True RMS vertical acceleration of the robot at `x` (m/s²): ω²|w(x)|/√2.
    pub fn robot_rms_acceleration(&self, x: f64) -> Result<f64, Error> {
        let (sys, u) = self.solve_at(x)?;
        let w = sys.attachments[self.robot].displacement(&u).abs();
        let omega = 2.0 * std::f64::consts::PI * self.frequency_hz;
        Ok(omega * omega * w / std::f64::consts::SQRT_2)
    }

    /// RMS displacement along the whole span with the robot at `x` (m): the span's
    /// overall vibration, √(mean over 201 stations of |w|²/2).
    pub fn span_rms_displacement(&self, x: f64) -> Result<f64, Error> {
        let (sys, u) = self.solve_at(x)?;
        let l = sys.mesh.length();
        let n = 201;
        let s: f64 = (0..n)
            .map(|i| {
                sys.displacement_at(&u, l * i as f64 / (n - 1) as f64)
                    .abs()
                    .powi(2)
                    / 2.0
            })
            .sum();
        Ok((s / n as f64).sqrt())
    }
}

/// What the sensor is reading: the true RMS acceleration of the robot at a position.
pub trait Truth: Sync {
    /// True RMS vertical acceleration of the robot at `x` (m/s²).
    fn rms(&self, x: f64) -> Result<f64, Error>;
    /// Excitation frequency (Hz).
    fn frequency_hz(&self) -> f64;
    /// Positions the robot may take (m).
    fn bounds_m(&self) -> (f64, f64);
}

impl Truth for Rig {
    fn rms(&self, x: f64) -> Result<f64, Error> {
        self.robot_rms_acceleration(x)
    }
    fn frequency_hz(&self) -> f64 {
        self.frequency_hz
    }
    fn bounds_m(&self) -> (f64, f64) {
        self.bounds_m
    }
}

/// The true RMS acceleration tabulated on a fine grid and interpolated (cubic), so that
/// thousands of simulated runs cost no solves; its interpolation error is
/// measured against exact solves in the tests.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    x0: f64,
    dx: f64,
    g: Vec<f64>,
    frequency_hz: f64,
    bounds_m: (f64, f64),
}

impl Curve {
    /// Tabulates `rig` every `step_m` over its bounds (solves in parallel).
    pub fn tabulate(rig: &Rig, step_m: f64) -> Result<Curve, Error> {
        use rayon::prelude::*;
        let (a, b) = rig.bounds_m;
        let n = (((b - a) / step_m).ceil() as usize).max(3);
        let dx = (b - a) / n as f64;
        let g = (0..=n)
            .into_par_iter()
            .map(|i| rig.robot_rms_acceleration(a + dx * i as f64))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Curve {
            x0: a,
            dx,
            g,
            frequency_hz: rig.frequency_hz,
            bounds_m: rig.bounds_m,
        })
    }

    /// Interpolated value at `x` (Catmull–Rom cubic between grid points).
    pub fn at(&self, x: f64) -> f64 {
        let n = self.g.len() - 1;
        let t = ((x - self.x0) / self.dx).clamp(0.0, n as f64);
        let i = (t.floor() as usize).min(n - 1);
        let u = t - i as f64;
        let p = |k: isize| self.g[(i as isize + k).clamp(0, n as isize) as usize];
        let (p0, p1, p2, p3) = (p(-1), p(0), p(1), p(2));
        0.5 * (2.0 * p1
            + (-p0 + p2) * u
            + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * u * u
            + (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * u * u * u)
    }

    /// Grid positions and values.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.g
            .iter()
            .enumerate()
            .map(|(i, g)| (self.x0 + self.dx * i as f64, *g))
    }

    /// The local maximum nearest `x` (m): climb the grid, then golden-section the cubic.
    pub fn local_max_near(&self, x: f64) -> f64 {
        let n = self.g.len() - 1;
        let mut i = (((x - self.x0) / self.dx).round().clamp(0.0, n as f64)) as usize;
        loop {
            let left = if i > 0 {
                self.g[i - 1]
            } else {
                f64::NEG_INFINITY
            };
            let right = if i < n {
                self.g[i + 1]
            } else {
                f64::NEG_INFINITY
            };
            if right > self.g[i] && right >= left {
                i += 1;
            } else if left > self.g[i] {
                i -= 1;
            } else {
                break;
            }
        }
        let a = self.x0 + self.dx * (i.max(1) - 1) as f64;
        let b = self.x0 + self.dx * (i + 1).min(n) as f64;
        golden_max(a, b, 1e-5, &|x| Ok(self.at(x))).expect("interpolation cannot fail")
    }
}

impl Truth for Curve {
    fn rms(&self, x: f64) -> Result<f64, Error> {
        Ok(self.at(x))
    }
    fn frequency_hz(&self) -> f64 {
        self.frequency_hz
    }
    fn bounds_m(&self) -> (f64, f64) {
        self.bounds_m
    }
}

/// One sensor reading of a sine of true RMS `rms` (m/s²) at `frequency_hz`: `sensor.samples`
/// samples from a random phase, with noise, clipping and quantisation; returns G_RMS (m/s²).
pub fn read(rms: f64, frequency_hz: f64, sensor: &Sensor, rng: &mut Rng) -> f64 {
    let omega = 2.0 * std::f64::consts::PI * frequency_hz;
    let amp = rms * std::f64::consts::SQRT_2;
    let phase = 2.0 * std::f64::consts::PI * rng.uniform();
    let lsb = 2.0 * sensor.range_m_s2 / (1u64 << sensor.bits.min(52)) as f64;
    let mut sum = 0.0;
    // the sine by rotation: (c, s) ← (c, s)·e^{iωΔt}, one complex product per sample
    let (dc, ds) = (
        (omega / sensor.rate_hz).cos(),
        (omega / sensor.rate_hz).sin(),
    );
    let (mut c, mut sn) = (phase.cos(), phase.sin());
    for _ in 0..sensor.samples {
        let mut a = amp * sn;
        (c, sn) = (c * dc - sn * ds, sn * dc + c * ds);
        if sensor.noise_m_s2 > 0.0 {
            a += sensor.noise_m_s2 * rng.normal();
        }
        let a = (a.clamp(-sensor.range_m_s2, sensor.range_m_s2) / lsb).round() * lsb;
        sum += a * a;
    }
    (sum / sensor.samples.max(1) as f64).sqrt()
}

/// One stop of a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Stop {
    /// Position (m).
    pub position_m: f64,
    /// Reading there (m/s²).
    pub g_rms_m_s2: f64,
    /// What the strategy decided after this reading.
    pub decision: String,
}

/// What a strategy wants next.
#[derive(Debug, Clone, PartialEq)]
pub enum Next {
    /// Move to this position (m) and read.
    MoveTo(f64, String),
    /// Read again where the robot is (verification).
    Resample(String),
    /// Done: the robot believes it is at the antinode.
    Stop(String),
}

/// An antinode-search strategy: given the stops so far, where to go next.
pub trait Strategy {
    /// Short name.
    fn name(&self) -> &'static str;
    /// The next action after the readings in `path` (never empty), within `bounds` (m).
    fn next(&mut self, path: &[Stop], bounds: (f64, f64)) -> Next;
}

/// The seed's hill-climb: fixed step, margin, reversal.
#[derive(Debug, Clone)]
pub struct HillClimb {
    /// Step (m) (final tuning in the thesis: 0.0875).
    pub step_m: f64,
    /// Margin (m/s²) within which two readings count as equal (thesis code: 0.2).
    pub margin_m_s2: f64,
    direction: f64,
}

impl HillClimb {
    /// A hill-climb starting towards +x.
    pub fn new(step_m: f64, margin_m_s2: f64) -> Self {
        Self {
            step_m,
            margin_m_s2,
            direction: 1.0,
        }
    }
}

/// Moves `from` by `step` in `direction`, turning back at a bound; returns the target and
/// the direction taken.
fn bounded_step(from: f64, step: f64, direction: f64, bounds: (f64, f64)) -> (f64, f64) {
    let to = from + direction * step;
    if to < bounds.0 || to > bounds.1 {
        let back = from - direction * step;
        (back.clamp(bounds.0, bounds.1), -direction)
    } else {
        (to, direction)
    }
}

impl Strategy for HillClimb {
    fn name(&self) -> &'static str {
        "hill"
    }
    fn next(&mut self, path: &[Stop], bounds: (f64, f64)) -> Next {
        let here = path.last().expect("a run starts with a reading");
        if path.len() >= 2 {
            let prev = &path[path.len() - 2];
            let d = here.g_rms_m_s2 - prev.g_rms_m_s2;
            if d.abs() <= self.margin_m_s2 {
                return Next::Stop("within margin: antinode declared".into());
            }
            if d < 0.0 {
                self.direction = -self.direction;
            }
        }
        let (to, dir) = bounded_step(here.position_m, self.step_m, self.direction, bounds);
        let why = if dir != self.direction {
            "bound: turn back"
        } else if path.len() >= 2 && (here.g_rms_m_s2 < path[path.len() - 2].g_rms_m_s2) {
            "fell: reverse"
        } else {
            "rose: keep going"
        };
        self.direction = dir;
        Next::MoveTo(to, why.into())
    }
}

/// The seed's proposed scan: traverse [from, to] in fixed steps, return to the best stop,
/// verify by resampling.
#[derive(Debug, Clone)]
pub struct Scan {
    /// Step (m).
    pub step_m: f64,
    /// Region scanned (m); the scan starts at whichever end is nearer the robot.
    pub region_m: (f64, f64),
    stage: u8,
    direction: f64,
    best: Option<(f64, f64)>,
}

impl Scan {
    /// A scan of `region_m` in steps of `step_m`.
    pub fn new(step_m: f64, region_m: (f64, f64)) -> Self {
        Self {
            step_m,
            region_m,
            stage: 0,
            direction: 1.0,
            best: None,
        }
    }
}

impl Strategy for Scan {
    fn name(&self) -> &'static str {
        "scan"
    }
    fn next(&mut self, path: &[Stop], bounds: (f64, f64)) -> Next {
        let here = path.last().expect("a run starts with a reading");
        let (a, b) = (self.region_m.0.max(bounds.0), self.region_m.1.min(bounds.1));
        match self.stage {
            0 => {
                // drive to the nearer end of the region; the scan starts there
                self.stage = 1;
                let (start, dir) = if (here.position_m - a).abs() <= (here.position_m - b).abs() {
                    (a, 1.0)
                } else {
                    (b, -1.0)
                };
                self.direction = dir;
                if (here.position_m - start).abs() < 1e-12 {
                    return self.next(path, bounds);
                }
                Next::MoveTo(start, "to the region's nearer end".into())
            }
            1 => {
                if self.best.is_none_or(|(_, g)| here.g_rms_m_s2 > g) {
                    self.best = Some((here.position_m, here.g_rms_m_s2));
                }
                let to = here.position_m + self.direction * self.step_m;
                if to > b + 1e-12 || to < a - 1e-12 {
                    self.stage = 2;
                    let (x, _) = self.best.expect("at least one reading");
                    return Next::MoveTo(x, "scan done: back to the best stop".into());
                }
                Next::MoveTo(to, "scanning".into())
            }
            2 => {
                self.stage = 3;
                Next::Resample("verify the best stop".into())
            }
            _ => Next::Stop("verified".into()),
        }
    }
}

/// Ours: bracket the maximum with fixed steps, jump to the vertex of the parabola through
/// the bracketing readings, halve the step, repeat until the step is below `resolution_m`.
#[derive(Debug, Clone)]
pub struct Parabolic {
    /// Initial step (m).
    pub step_m: f64,
    /// Stop when the step falls below this (m).
    pub resolution_m: f64,
    direction: f64,
    step: f64,
    done: bool,
}

impl Parabolic {
    /// A parabolic search with initial step `step_m` and final resolution `resolution_m`.
    pub fn new(step_m: f64, resolution_m: f64) -> Self {
        Self {
            step_m,
            resolution_m,
            direction: 1.0,
            step: step_m,
            done: false,
        }
    }
}

impl Strategy for Parabolic {
    fn name(&self) -> &'static str {
        "parabolic"
    }
    fn next(&mut self, path: &[Stop], bounds: (f64, f64)) -> Next {
        if self.done {
            return Next::Stop("at the final vertex: antinode declared".into());
        }
        let here = path.last().expect("a run starts with a reading");
        let n = path.len();
        if n >= 2 && here.g_rms_m_s2 < path[n - 2].g_rms_m_s2 {
            if n >= 3 {
                // the last three stops bracket a maximum when the middle one is highest
                // and the outer two lie on either side of it
                let (p0, p1, p2) = (&path[n - 3], &path[n - 2], &path[n - 1]);
                let (x0, x1, x2) = (p0.position_m, p1.position_m, p2.position_m);
                let (g0, g1, g2) = (p0.g_rms_m_s2, p1.g_rms_m_s2, p2.g_rms_m_s2);
                if g1 >= g0 && (x0 - x1) * (x2 - x1) < 0.0 {
                    // vertex of the parabola through three points (any spacing)
                    let num = (x1 - x0).powi(2) * (g1 - g2) - (x1 - x2).powi(2) * (g1 - g0);
                    let den = (x1 - x0) * (g1 - g2) - (x1 - x2) * (g1 - g0);
                    let x = if den != 0.0 { x1 - 0.5 * num / den } else { x1 };
                    let x = x.clamp(x0.min(x2), x0.max(x2)).clamp(bounds.0, bounds.1);
                    self.step *= 0.5;
                    if self.step < self.resolution_m {
                        self.done = true;
                        return Next::MoveTo(
                            x,
                            format!("final vertex (step now {:.4} m)", self.step),
                        );
                    }
                    return Next::MoveTo(x, "vertex of the bracketing parabola".into());
                }
            }
            self.direction = -self.direction;
        }
        let (to, dir) = bounded_step(here.position_m, self.step, self.direction, bounds);
        self.direction = dir;
        Next::MoveTo(to, "climb".into())
    }
}

/// The result of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Strategy name.
    pub strategy: String,
    /// Every stop in order (the first is the start).
    pub path: Vec<Stop>,
    /// Final position (m).
    pub final_m: f64,
    /// Total distance driven (m).
    pub distance_m: f64,
    /// Time spent driving, settling and sampling (s).
    pub time_s: f64,
    /// True when the strategy declared the antinode (false: the step limit ended the run).
    pub converged: bool,
}

/// Runs `strategy` from `start_m` for at most `max_steps` stops.
pub fn run(
    truth: &dyn Truth,
    strategy: &mut dyn Strategy,
    start_m: f64,
    sensor: &Sensor,
    drive: &Drive,
    seed: u64,
    max_steps: usize,
) -> Result<Run, Error> {
    let mut rng = Rng::new(seed);
    let bounds = truth.bounds_m();
    let f = truth.frequency_hz();
    let reading =
        |x: f64, rng: &mut Rng| -> Result<f64, Error> { Ok(read(truth.rms(x)?, f, sensor, rng)) };
    let start = start_m.clamp(bounds.0, bounds.1);
    let first = reading(start, &mut rng)?;
    let mut path = vec![Stop {
        position_m: start,
        g_rms_m_s2: first,
        decision: "start".into(),
    }];
    let (mut distance, mut time) = (0.0, sensor.sampling_time_s());
    let mut converged = false;
    for _ in 0..max_steps {
        let here = path.last().expect("nonempty").position_m;
        match strategy.next(&path, bounds) {
            Next::Stop(why) => {
                path.last_mut().expect("nonempty").decision = why;
                converged = true;
                break;
            }
            Next::Resample(why) => {
                path.last_mut().expect("nonempty").decision = why;
                let g = reading(here, &mut rng)?;
                time += sensor.sampling_time_s();
                path.push(Stop {
                    position_m: here,
                    g_rms_m_s2: g,
                    decision: String::new(),
                });
            }
            Next::MoveTo(x, why) => {
                let x = x.clamp(bounds.0, bounds.1);
                path.last_mut().expect("nonempty").decision = why;
                let d = (x - here).abs();
                distance += d;
                time += d / drive.speed_m_s + drive.settle_s + sensor.sampling_time_s();
                let g = reading(x, &mut rng)?;
                path.push(Stop {
                    position_m: x,
                    g_rms_m_s2: g,
                    decision: String::new(),
                });
            }
        }
    }
    if !converged {
        path.last_mut().expect("nonempty").decision = format!("step limit {max_steps} reached");
    }
    Ok(Run {
        strategy: strategy.name().to_string(),
        final_m: path.last().expect("nonempty").position_m,
        path,
        distance_m: distance,
        time_s: time,
        converged,
    })
}

/// Golden-section search for the maximum of `f` on [a, b] to `tol` (m).
pub fn golden_max(
    mut a: f64,
    mut b: f64,
    tol: f64,
    f: &dyn Fn(f64) -> Result<f64, Error>,
) -> Result<f64, Error> {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    while (b - a).abs() > tol {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d)?;
        }
    }
    Ok(0.5 * (a + b))
}

/// The local maximum of the robot's own RMS acceleration nearest `x` (m): climb a coarse
/// grid of `step` to a peak, then golden-section to 0.1 mm.
pub fn local_maximum(rig: &Rig, x: f64, step: f64) -> Result<f64, Error> {
    let g = |x: f64| rig.robot_rms_acceleration(x);
    let (lo, hi) = rig.bounds_m;
    let mut x = x.clamp(lo, hi);
    let mut gx = g(x)?;
    let up = g((x + step).min(hi))?;
    let dir = if up >= gx { 1.0 } else { -1.0 };
    loop {
        let nx = (x + dir * step).clamp(lo, hi);
        let gn = g(nx)?;
        if gn <= gx || nx == x {
            break;
        }
        x = nx;
        gx = gn;
    }
    golden_max((x - step).max(lo), (x + step).min(hi), 1e-4, &g)
}

/// The position in [a, b] (m) that minimises the span's overall RMS displacement with the
/// robot there, on a grid of `step` refined by golden section.
pub fn quietest_position(rig: &Rig, (a, b): (f64, f64), step: f64) -> Result<f64, Error> {
    let n = (((b - a) / step).ceil() as usize).max(2);
    let mut best = (a, f64::INFINITY);
    for i in 0..=n {
        let x = a + (b - a) * i as f64 / n as f64;
        let v = rig.span_rms_displacement(x)?;
        if v < best.1 {
            best = (x, v);
        }
    }
    let h = (b - a) / n as f64;
    golden_max((best.0 - h).max(a), (best.0 + h).min(b), 1e-4, &|x| {
        rig.span_rms_displacement(x).map(|v| -v)
    })
}

/// Why [`robot_attachment`] found no robot.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum NoRobot {
    /// No attachment has the name asked for.
    Named(String),
    /// The model has no attachment at all.
    NoAttachments,
}

/// Which attachment is the robot: the one named `name`; without a name, the one named
/// `robot`, else the first.
///
/// # Errors
/// [`NoRobot`] says which lookup failed; the caller words it for its own interface (the
/// model's error for [`NoRobot::NoAttachments`] is [`no_robot_error`]).
pub fn robot_attachment(model: &Model, name: Option<&str>) -> Result<usize, NoRobot> {
    let position = |n: &str| model.attachments.iter().position(|a| a.name == n);
    match name {
        Some(n) => position(n).ok_or_else(|| NoRobot::Named(n.to_string())),
        None => position("robot")
            .or((!model.attachments.is_empty()).then_some(0))
            .ok_or(NoRobot::NoAttachments),
    }
}

/// The input error of a model with no attachment to be the robot.
pub fn no_robot_error(model: &Model) -> Error {
    InputError::new(
        &model.source,
        "attachments",
        "the model has no robot: add an [[attachments]] entry",
    )
    .into()
}

/// Half the conductor's wavelength at `f_hz` (m), π/k: one loop, the half-width of the
/// default scan region (one wavelength centred on the start, so it holds an antinode) and of
/// the stretch searched for the quietest position.
pub fn loop_half_m(model: &Model, f_hz: f64) -> f64 {
    let c = &model.conductor;
    std::f64::consts::PI
        / crate::analytic::wavenumber(
            f_hz,
            c.tension_n,
            c.flexural_rigidity_nm2,
            c.mass_per_length_kg_m,
        )
}

/// One run of a strategy with what it is judged against: the local maximum of the robot's
/// response nearest where it stopped and the quietest position of the span within a loop of
/// that maximum.
#[derive(Debug, Clone, PartialEq)]
pub struct JudgedRun {
    /// The run.
    pub run: Run,
    /// The local maximum of the robot's RMS acceleration nearest the final position (m).
    pub local_maximum_m: f64,
    /// Where in one loop around the local maximum the span's RMS displacement is least (m).
    pub quietest_position_m: f64,
}

/// What one `track` run needs besides the rig and the strategy's name.
#[derive(Debug, Clone, Copy)]
pub struct RunRequest<'a> {
    /// Stride of the strategies (m).
    pub step_m: f64,
    /// Margin of the hill climb (m/s²).
    pub margin_m_s2: f64,
    /// The scan strategy's region (m).
    pub region_m: (f64, f64),
    /// Where the robot starts (m).
    pub start_m: f64,
    /// The robot's sensor.
    pub sensor: &'a Sensor,
    /// The robot's drive.
    pub drive: &'a Drive,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// Most stops.
    pub max_steps: usize,
}

/// Runs the strategy `name` on `rig` as `req` says and judges it ([`JudgedRun`]); `None`
/// for an unknown strategy name.
///
/// # Errors
/// A solve that fails.
pub fn judged_run(rig: &Rig, name: &str, req: &RunRequest) -> Option<Result<JudgedRun, Error>> {
    let mut s = strategy(name, req.step_m, req.margin_m_s2, req.region_m)?;
    Some((|| {
        let run = self::run(
            rig,
            s.as_mut(),
            req.start_m,
            req.sensor,
            req.drive,
            req.seed,
            req.max_steps,
        )?;
        let local = local_maximum(rig, run.final_m, req.step_m / 4.0)?;
        let loop_half = loop_half_m(&rig.model, rig.frequency_hz);
        let quiet = quietest_position(
            rig,
            (
                (local - loop_half).max(rig.bounds_m.0),
                (local + loop_half).min(rig.bounds_m.1),
            ),
            0.01,
        )?;
        Ok(JudgedRun {
            run,
            local_maximum_m: local,
            quietest_position_m: quiet,
        })
    })())
}

/// Builds a strategy by name: `hill`, `scan` (over `region`) or `parabolic`.
pub fn strategy(
    name: &str,
    step_m: f64,
    margin_m_s2: f64,
    region_m: (f64, f64),
) -> Option<Box<dyn Strategy>> {
    match name {
        "hill" => Some(Box::new(HillClimb::new(step_m, margin_m_s2))),
        "scan" => Some(Box::new(Scan::new(step_m, region_m))),
        "parabolic" => Some(Box::new(Parabolic::new(step_m, PARABOLIC_RESOLUTION_M))),
        _ => None,
    }
}

/// Names accepted by [`strategy`].
pub const STRATEGIES: [&str; 3] = ["hill", "scan", "parabolic"];

/// Final resolution of the [`Parabolic`] strategy built by [`strategy`] (m).
pub const PARABOLIC_RESOLUTION_M: f64 = 0.01;

/// Statistics of many runs of one strategy at one excitation.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StudyRow {
    /// Strategy name.
    pub strategy: String,
    /// Label of the excitation (e.g. `mode 8`).
    pub excitation: String,
    /// Excitation frequency (Hz).
    pub frequency_hz: f64,
    /// Sensor noise (m/s²).
    pub noise_m_s2: f64,
    /// Runs.
    pub runs: usize,
    /// Share of runs ending within `tolerance_m` of the local maximum they climbed to.
    pub success_rate: f64,
    /// Share of runs that declared an antinode more than `tolerance_m` from any maximum.
    pub stall_rate: f64,
    /// Median stops.
    pub median_stops: f64,
    /// Median distance driven (m).
    pub median_distance_m: f64,
    /// Median time (s).
    pub median_time_s: f64,
    /// Median |final − local maximum| (m).
    pub median_error_m: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Runs `runs` simulated searches on `curve` with random starts (uniform over the bounds)
/// and noise seeds, in parallel; success is ending within `tolerance_m` of the local
/// maximum nearest the final position. A scan covers `scan_half_width_m` either side of
/// its start.
#[allow(clippy::too_many_arguments)]
pub fn study(
    curve: &Curve,
    excitation: &str,
    name: &str,
    step_m: f64,
    margin_m_s2: f64,
    sensor: &Sensor,
    drive: &Drive,
    runs: usize,
    seed: u64,
    tolerance_m: f64,
    max_steps: usize,
    scan_half_width_m: f64,
) -> Result<StudyRow, Error> {
    use rayon::prelude::*;
    let (a, b) = curve.bounds_m;
    let results: Vec<(Run, f64)> = (0..runs)
        .into_par_iter()
        .map(|i| {
            let mut rng = Rng::new(seed ^ (i as u64).wrapping_mul(0x1000_0000_01b3));
            let start = a + (b - a) * rng.uniform();
            let region = (
                (start - scan_half_width_m).max(a),
                (start + scan_half_width_m).min(b),
            );
            let mut s = strategy(name, step_m, margin_m_s2, region).expect("known strategy");
            let r = run(curve, s.as_mut(), start, sensor, drive, rng.0, max_steps)?;
            let err = (r.final_m - curve.local_max_near(r.final_m)).abs();
            Ok((r, err))
        })
        .collect::<Result<_, Error>>()?;
    let n = results.len().max(1) as f64;
    let ok = results.iter().filter(|(_, e)| *e <= tolerance_m).count() as f64;
    let stalls = results
        .iter()
        .filter(|(r, e)| r.converged && *e > tolerance_m)
        .count() as f64;
    Ok(StudyRow {
        strategy: name.to_string(),
        excitation: excitation.to_string(),
        frequency_hz: curve.frequency_hz,
        noise_m_s2: sensor.noise_m_s2,
        runs,
        success_rate: ok / n,
        stall_rate: stalls / n,
        median_stops: median(results.iter().map(|(r, _)| r.path.len() as f64).collect()),
        median_distance_m: median(results.iter().map(|(r, _)| r.distance_m).collect()),
        median_time_s: median(results.iter().map(|(r, _)| r.time_s).collect()),
        median_error_m: median(results.iter().map(|(_, e)| *e).collect()),
    })
}
