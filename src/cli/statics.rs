//! `spanfe static MODEL`: the sagged conductor under gravity; [`crate::report::statics`]
//! writes its table, CSV and JSON.

use super::{emit, usage_error, Args};
use crate::error::Error;
use crate::report::statics::StaticDoc;
use crate::report::Document;
use crate::statics::{self, StaticPoint};

/// Stations of the sag profile when `--stations` is not given.
const DEFAULT_STATIONS: usize = 101;
/// Largest `--stations` accepted.
const MAX_STATIONS: usize = 1_000_000;

/// `spanfe static MODEL [--stations K]`.
pub(super) fn cmd_static(args: &Args) -> Result<(), Error> {
    let path = args.model_path()?;
    let format = args.format()?;
    let stations = args
        .positive_integer("stations")?
        .unwrap_or(DEFAULT_STATIONS);
    if !(2..=MAX_STATIONS).contains(&stations) {
        return Err(usage_error(
            "--stations",
            format!(
                "expected 2 to {MAX_STATIONS} stations, both supports included (got {stations})"
            ),
        ));
    }
    let model = args.load_model(&path)?;
    crate::warnings::report(&model);
    statics::requirements(&model)?;
    let choice = statics::static_mesh(&model);
    choice.require_resolved(&model)?;
    let state = crate::fe::static_state(&model, choice.mesh.clone())?;
    let profile: Vec<StaticPoint> = (0..stations)
        .map(|i| state.at_horizontal(model.conductor.length_m * i as f64 / (stations - 1) as f64))
        .collect();
    emit(
        args,
        StaticDoc::new(&model, &choice, &state, &profile).render(format),
    )
}
