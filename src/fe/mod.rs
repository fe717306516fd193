//! From a model and a mesh to a system: the one door every analysis goes through.
//!
//! [`discretise()`] is the only place that decides taut or sagged (it alone reads
//! `[gravity]`); below it, one numbering ([`dofs`]), one pattern and block scatter
//! ([`scatter`]) and one construction of a device's coupling through the shape functions
//! at its position, with the device blocks it adds ([`coupling`]), serve both kinds of span;
//! [`statics`] finds the sagged static state a sagged system is linearised about (also
//! reachable as `spanfe::statics`). Nothing in `fe` is used by what it is built from (model,
//! mesh, elements, banded algebra), so the layers have no cycle.
//!
//! ```
//! use spanfe::{fe, mesh::Mesh, model::Model};
//! let model = Model::from_toml_str(r#"
//!     [conductor]
//!     length = 7.32
//!     mass_per_length = 0.3493
//!     tension = 872.0
//!     diameter = 0.0144
//!     youngs_modulus = 71e9
//!     [supports]
//!     left = "pinned"
//!     right = "pinned"
//! "#, "example.toml").unwrap();
//! let sys = fe::discretise(&model, Mesh::uniform(7.32, 50)).unwrap();
//! // the quintic element (the default here): (w, θ) at 51 nodes, less w at both pinned
//! // ends, and two interior unknowns in each of the 50 elements
//! assert_eq!(sys.len(), 100 + 2 * 50);
//! ```

pub mod coupling;
pub mod discretise;
pub mod dofs;
pub mod scatter;
pub mod statics;
pub mod system;

pub use coupling::{AscendingLocator, PointCoupling};
pub use discretise::{discretise, discretise_with_state, static_state};
pub use dofs::{DofMap, Fields};
pub use system::{Prestress, System};

/// Fewest elements a thread takes when the element-wise work of a static evaluation or of a
/// sagged assembly is shared out: below some hundreds of elements the whole loop costs
/// less than handing it to a second thread.
pub(crate) const PARALLEL_ELEMENTS: usize = 128;
