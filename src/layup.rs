//! Stranded conductors: the concentric layup of round wires, and the section properties that
//! follow from it — area, axial stiffness, mass per length, outer diameter, and the two
//! bounds of the bending stiffness.
//!
//! A layup is a list of layers from the centre outwards. A layer is `n` round wires of
//! diameter `d` and modulus `E`, laid as a helix of lay angle α (the angle between a wire and
//! the conductor axis) on a circle of pitch radius `r`:
//!
//! * the first layer is a single straight centre wire (r = 0), or a ring of `n ≥ 2` wires
//!   touching each other, r = d / (2 sin(π/n));
//! * every further layer rests on the one below it: r = R_below + d/2, where R_below is the
//!   outer radius of the layer below.
//!
//! The lay is given as an angle or as a *lay ratio* k: the lay length (the axial length of
//! one turn of the helix) over the outer diameter of that layer, the convention of the
//! conductor standards. Then tan α = π·2r / (k·2(r + d/2)).
//!
//! ## Section properties
//!
//! With A = π d²/4 the cross-section of one wire (normal to the wire):
//!
//! ```text
//! area                  Σ n A                           (the catalogue's "total area")
//! mass per length       Σ n ρ A / cos α                 (a helical wire is 1/cos α longer)
//! axial rigidity EA     Σ n E A cos³α                   (strain and force both project)
//! EI_min (slipping)     Σ n E π d⁴/64 · cos α           (each wire bends about its own axis)
//! EI_max (stuck)        EI_min + Σ_layers E A cos³α Σ_wires y²,   Σ_wires y² = n r²/2
//! ```
//!
//! *EI_min* is the bending stiffness when the wires slip freely on each other: each bends on
//! its own neutral axis. *EI_max* is the stiffness when friction holds them together: each
//! wire also carries the Steiner term E A y² about the conductor's neutral axis, y being the
//! wire centre's distance from that axis. Over the `n` equally spaced wires of a ring,
//! Σ y² = Σ r² sin²θᵢ = n r²/2 for any orientation when n ≥ 3 (and on average when n = 2).
//! The lay factors cos α (on the wire's own bending) and cos³α (on its axial stiffness)
//! follow the stick–slip treatment of conductor bending in the literature (e.g. Papailiou,
//! IEEE Trans. Power Delivery 12(4), 1997); with lay angles of 10–15° they change the
//! bounds by at most a few per cent. Straight wires (α = 0) drop them.
//!
//! A real conductor's effective EI lies between the bounds and depends on the curvature and
//! the tension (the wires stick at small curvature and slip progressively), which is why
//! `spanfe fit` identifies it from measured frequencies.
//!
//! ```
//! use spanfe::layup::{Layer, Lay, Layup};
//! // one straight wire: both bounds are E π d⁴/64
//! let wire = Layup::new(vec![Layer::new(1, 0.004, 70e9, 2703.0, Lay::Straight)]).unwrap();
//! let ei = 70e9 * std::f64::consts::PI * 0.004f64.powi(4) / 64.0;
//! assert!((wire.flexural_rigidity_min_nm2() / ei - 1.0).abs() < 1e-14);
//! assert!((wire.flexural_rigidity_max_nm2() / ei - 1.0).abs() < 1e-14);
//! ```

use std::f64::consts::PI;

/// Standard densities of conductor wire materials (kg/m³).
pub mod density {
    /// Hard-drawn aluminium conductor wire, 2703 kg/m³: the value the conductor standards
    /// (IEC 60889, and the 2.703 g/cm³ of ASTM B230 for 1350 aluminium) use to compute mass.
    pub const ALUMINIUM_KG_M3: f64 = 2703.0;
    /// Zinc-coated steel core wire, 7780 kg/m³: the value of the standards for steel core
    /// wire (IEC 60888, ASTM B498).
    pub const STEEL_KG_M3: f64 = 7780.0;

    /// The density of a named material (`"aluminium"`, `"aluminum"` or `"steel"`), or `None`.
    pub fn of_material(name: &str) -> Option<f64> {
        match name {
            "aluminium" | "aluminum" => Some(ALUMINIUM_KG_M3),
            "steel" => Some(STEEL_KG_M3),
            _ => None,
        }
    }
}

/// How a layer's wires are laid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lay {
    /// Parallel to the conductor axis (α = 0); always the case for a single centre wire.
    Straight,
    /// Lay angle α between wire and conductor axis (rad), 0 ≤ α < π/2.
    Angle(f64),
    /// Lay ratio: lay length over the layer's outer diameter (dimensionless, > 0).
    Ratio(f64),
}

/// One layer of round wires.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Number of wires in the layer.
    pub wires: usize,
    /// Wire diameter (m).
    pub wire_diameter_m: f64,
    /// Young's modulus of the wire material (Pa).
    pub youngs_modulus_pa: f64,
    /// Density of the wire material (kg/m³).
    pub density_kg_m3: f64,
    /// The lay.
    pub lay: Lay,
}

impl Layer {
    /// A layer of `wires` wires of diameter `d_m` (m), modulus `e_pa` (Pa) and density
    /// `rho_kg_m3` (kg/m³), laid as `lay`.
    pub fn new(wires: usize, d_m: f64, e_pa: f64, rho_kg_m3: f64, lay: Lay) -> Layer {
        Layer {
            wires,
            wire_diameter_m: d_m,
            youngs_modulus_pa: e_pa,
            density_kg_m3: rho_kg_m3,
            lay,
        }
    }

    /// Cross-section of one wire normal to its own axis, π d²/4 (m²).
    pub fn wire_area_m2(&self) -> f64 {
        PI * self.wire_diameter_m.powi(2) / 4.0
    }
}

/// A checked concentric layup, with each layer's pitch radius and lay angle resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct Layup {
    /// The layers, centre outwards.
    pub layers: Vec<Layer>,
    /// Pitch radius of each layer: distance of its wire centres from the axis (m).
    pub pitch_radius_m: Vec<f64>,
    /// Lay angle of each layer (rad).
    pub lay_angle_rad: Vec<f64>,
}

impl Layup {
    /// Resolves the geometry of `layers` (centre outwards) and checks it: positive sizes and
    /// moduli, a single wire only at the centre, lay angles below 60°, and wires that fit on
    /// their layer's circle side by side. The error names the layer (1-based) and the reason.
    pub fn new(layers: Vec<Layer>) -> Result<Layup, String> {
        if layers.is_empty() {
            return Err("a layup needs at least one layer".into());
        }
        let mut pitch = Vec::with_capacity(layers.len());
        let mut angle = Vec::with_capacity(layers.len());
        let mut outer = 0.0f64;
        for (i, l) in layers.iter().enumerate() {
            let at = |reason: String| format!("layer {}: {reason}", i + 1);
            let d = l.wire_diameter_m;
            if l.wires == 0 {
                return Err(at("needs at least one wire".into()));
            }
            if !(d > 0.0 && d.is_finite()) {
                return Err(at(format!("wire diameter must be > 0 m (got {d})")));
            }
            if !(l.youngs_modulus_pa > 0.0 && l.youngs_modulus_pa.is_finite()) {
                return Err(at(format!(
                    "Young's modulus must be > 0 Pa (got {})",
                    l.youngs_modulus_pa
                )));
            }
            if !(l.density_kg_m3 > 0.0 && l.density_kg_m3.is_finite()) {
                return Err(at(format!(
                    "density must be > 0 kg/m³ (got {})",
                    l.density_kg_m3
                )));
            }
            let r = if i == 0 {
                if l.wires == 1 {
                    0.0
                } else {
                    d / (2.0 * (PI / l.wires as f64).sin())
                }
            } else {
                if l.wires == 1 {
                    return Err(at("a single wire can only be the centre layer".into()));
                }
                outer + d / 2.0
            };
            let a = match l.lay {
                Lay::Straight => 0.0,
                _ if r == 0.0 => {
                    return Err(at("a centre wire is straight: give it no lay".into()));
                }
                Lay::Angle(a) => a,
                Lay::Ratio(k) => {
                    if !(k > 0.0 && k.is_finite()) {
                        return Err(at(format!("lay ratio must be > 0 (got {k})")));
                    }
                    (PI * 2.0 * r / (k * 2.0 * (r + d / 2.0))).atan()
                }
            };
            if !(0.0..PI / 3.0).contains(&a) {
                return Err(at(format!(
                    "lay angle must lie in [0°, 60°) (got {:.2}°)",
                    a.to_degrees()
                )));
            }
            if l.wires >= 2 {
                // side by side on the circle, each wire's section cut by the plane normal to
                // the conductor is d/cos α wide along the circle
                let need = l.wires as f64 * d / a.cos();
                let room = 2.0 * PI * r;
                if need > room * (1.0 + 1e-9) {
                    return Err(at(format!(
                        "{} wires of {:.3} mm at lay angle {:.2}° need {:.2} mm of circumference; the layer's circle has {:.2} mm",
                        l.wires,
                        d * 1e3,
                        a.to_degrees(),
                        need * 1e3,
                        room * 1e3
                    )));
                }
            }
            outer = r + d / 2.0;
            pitch.push(r);
            angle.push(a);
        }
        let layup = Layup {
            layers,
            pitch_radius_m: pitch,
            lay_angle_rad: angle,
        };
        // moduli and sizes each finite can still overflow in the sums (E = 1e308 on six
        // wires): the model would carry infinite rigidities into every solve and report
        let derived = [
            layup.mass_per_length_kg_m(),
            layup.axial_rigidity_n(),
            layup.flexural_rigidity_max_nm2(),
        ];
        if derived.iter().any(|v| !v.is_finite()) {
            return Err(
                "the layers' mass or rigidities overflow double precision: check the moduli, densities and diameters".into(),
            );
        }
        Ok(layup)
    }

    fn each(&self) -> impl Iterator<Item = (&Layer, f64, f64)> {
        self.layers
            .iter()
            .zip(&self.pitch_radius_m)
            .zip(&self.lay_angle_rad)
            .map(|((l, r), a)| (l, *r, *a))
    }

    /// Total number of wires.
    pub fn wire_count(&self) -> usize {
        self.layers.iter().map(|l| l.wires).sum()
    }

    /// Outer diameter over the last layer (m).
    pub fn outer_diameter_m(&self) -> f64 {
        let (l, r) = (
            self.layers.last().expect("a layup has layers"),
            *self.pitch_radius_m.last().expect("a layup has layers"),
        );
        2.0 * r + l.wire_diameter_m
    }

    /// Total area Σ n π d²/4 of the wires' own cross-sections (m²).
    pub fn area_m2(&self) -> f64 {
        self.layers
            .iter()
            .map(|l| l.wires as f64 * l.wire_area_m2())
            .sum()
    }

    /// Area of the wires of the given material density only (m²), e.g. the aluminium area
    /// of an ACSR conductor.
    pub fn area_of_density_m2(&self, density_kg_m3: f64) -> f64 {
        self.layers
            .iter()
            .filter(|l| l.density_kg_m3 == density_kg_m3)
            .map(|l| l.wires as f64 * l.wire_area_m2())
            .sum()
    }

    /// Mass per length Σ n ρ A / cos α (kg/m), including the extra length of helical wires.
    pub fn mass_per_length_kg_m(&self) -> f64 {
        self.each()
            .map(|(l, _, a)| l.wires as f64 * l.density_kg_m3 * l.wire_area_m2() / a.cos())
            .sum()
    }

    /// Axial rigidity Σ n E A cos³α (N), all wires sharing one axial strain.
    pub fn axial_rigidity_n(&self) -> f64 {
        self.each()
            .map(|(l, _, a)| {
                l.wires as f64 * l.youngs_modulus_pa * l.wire_area_m2() * a.cos().powi(3)
            })
            .sum()
    }

    /// Lower bound of the bending stiffness, wires slipping: Σ n E π d⁴/64 · cos α (N m²).
    pub fn flexural_rigidity_min_nm2(&self) -> f64 {
        self.each()
            .map(|(l, _, a)| {
                l.wires as f64 * l.youngs_modulus_pa * PI * l.wire_diameter_m.powi(4) / 64.0
                    * a.cos()
            })
            .sum()
    }

    /// Upper bound of the bending stiffness, wires stuck together: EI_min plus each layer's
    /// Steiner term E A cos³α · n r²/2 (N m²).
    pub fn flexural_rigidity_max_nm2(&self) -> f64 {
        self.flexural_rigidity_min_nm2()
            + self
                .each()
                .map(|(l, r, a)| {
                    l.youngs_modulus_pa
                        * l.wire_area_m2()
                        * a.cos().powi(3)
                        * l.wires as f64
                        * r
                        * r
                        / 2.0
                })
                .sum::<f64>()
    }
}
