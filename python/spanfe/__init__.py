"""spanfe: finite-element vibration of tensioned power-line conductors and the devices that
ride on them (point masses, absorbers, mobile damping robots).

The engine is the Rust library behind the ``spanfe`` command line; every function here runs
the same library code as the matching command, so the numbers equal the CLI's JSON. Units
are SI throughout (m, kg, N, Pa, s, Hz); positions are metres from the left support.

>>> import spanfe
>>> bench = spanfe.Model.from_toml("models/bench-final.toml")   # doctest: +SKIP
>>> table = bench.modes(count=5)                                # doctest: +SKIP
>>> table.frequency_hz                                          # doctest: +SKIP
array([ 3.46645...,  7.24496...,  11.60573..., 16.75556..., 22.83917...])
"""

from ._spanfe import (
    AeolianResult,
    FitResult,
    HarmonicResult,
    InputError,
    ModalResult,
    Mode,
    Model,
    SeverityCurve,
    SolveError,
    StaticResult,
    StudyResult,
    SweepResult,
    TrackRun,
    TransientResult,
    __version__,
    fit,
    study,
)

__all__ = [
    "AeolianResult",
    "FitResult",
    "HarmonicResult",
    "InputError",
    "ModalResult",
    "Mode",
    "Model",
    "SeverityCurve",
    "SolveError",
    "StaticResult",
    "StudyResult",
    "SweepResult",
    "TrackRun",
    "TransientResult",
    "__version__",
    "fit",
    "study",
]
