"""Fitting the effective tension T and bending stiffness EI to measured frequencies.

The bare final bench's five impact-hammer frequencies (seed thesis, Table 2.5; the same
numbers as validation/table-2.5-fitted/measured.toml), given as plain numbers.
Run:  python fit_tension_ei.py [--out FILE.png]
"""

import argparse
import pathlib

import spanfe

ROOT = pathlib.Path(__file__).resolve().parents[2]
MEASURED_HZ = [3.88, 7.38, 11.50, 15.47, 19.94]   # modes 1–5, Table 2.5


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", default="fit.png", help="plot file")
    args = parser.parse_args()

    bench = spanfe.Model.from_toml(ROOT / "models" / "bench-final.toml")
    print(bench)
    fit = spanfe.fit(bench, MEASURED_HZ, parameters=["tension", "flexural_rigidity"],
                     bounds={"tension": [500.0, 2000.0]})
    print(fit)
    for p in fit.parameters:
        print(f"  {p['name']:>18}: model {p['model']:.6g} {p['unit']}, fitted "
              f"{p['value']:.6g} ± {p['sigma']:.2g} {p['unit']}")
    print(f"RMS relative frequency error: {100 * fit.rms_relative_difference_model:.2f} % "
          f"(solid-circle beam) → {100 * fit.rms_relative_difference_fitted:.2f} % (fitted)")
    try:
        print(fit.to_pandas().to_string(index=False))
    except ImportError:
        pass

    # the fitted model is a Model like any other
    fitted = fit.fitted_model
    print("fitted model:", fitted)
    print("its first five modes [Hz]:", fitted.modes(count=5).frequency_hz.round(4))

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
        return fit
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(fit.n, fit.measured_hz, "ks", label="measured (Table 2.5)")
    ax.plot(fit.n, fit.model_hz, "o--", label="solid-circle beam, T = 872 N")
    ax.plot(fit.n, fit.fitted_hz, "o-", label="fitted T and EI")
    ax.set_xlabel("mode n")
    ax.set_ylabel("frequency [Hz]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"plot written to {args.out}")
    return fit


if __name__ == "__main__":
    main()
