"""The modal table of a new conductor, every mode in a band certified present, plotted.

A conductor that is not in models/: built from a dict, 250 m between clamps at 20 % of its
rated strength. Run:  python modal_table.py [--band F_LO F_HI] [--out FILE.png]
"""

import argparse
import math

import spanfe

# An illustrative ACSR conductor, with figures close to a 26/7 "Hawk": 21.8 mm, 0.975 kg/m,
# rated strength about 86.7 kN (tension = 20 % of it). EI is an assumed effective value
# between the stranded bounds; EA from the steel-aluminium composite is not needed here.
CONDUCTOR = {
    "name": "Illustrative ACSR (Hawk-like), 250 m, 20 % RTS",
    "conductor": {
        "length": 250.0,             # m
        "mass_per_length": 0.975,    # kg/m
        "tension": 17340.0,          # N
        "diameter": 0.0218,          # m
        "flexural_rigidity": 300.0,  # N m², assumed
    },
    "supports": {"left": "clamped", "right": "clamped"},
}


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--band", nargs=2, type=float, default=(3.0, 30.0), metavar="HZ")
    parser.add_argument("--out", default="modal-table.png", help="plot file (PNG/SVG/PDF)")
    args = parser.parse_args()

    model = spanfe.Model.from_dict(CONDUCTOR, source="modal_table.py")
    print(model)
    table = model.modes(band=tuple(args.band), shapes=True, stations=2001)
    print(table)
    c = table.certificate
    print(f"certificate: {c['expected']} modes expected in {c['band_hz']} Hz, "
          f"{c['returned']} returned, certified = {c['certified']}")

    # the taut string beside the engine: f_n = n/(2L)·√(T/m)
    L, T, m = model.length_m, model.tension_n, model.mass_per_length_kg_m
    string_hz = [n / (2 * L) * math.sqrt(T / m) for n in table.n]

    try:
        frame = table.to_pandas()
        frame["string_hz"] = string_hz
        frame["vs_string"] = frame["frequency_hz"] / frame["string_hz"] - 1
        cols = ["n", "frequency_hz", "string_hz", "vs_string", "loops", "modal_mass_kg"]
        shown = frame[cols] if len(frame) <= 20 else frame[cols].iloc[list(range(10)) + [-1]]
        print(shown.to_string(index=False, float_format=lambda x: f"{x:.6g}"))
    except ImportError:
        for mode, fs in list(zip(table, string_hz))[:20]:
            print(f"{mode.n:4d} {mode.frequency_hz:12.6f} Hz  string {fs:12.6f} Hz  "
                  f"loops {mode.loops}")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
        return
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 7))
    ax1.plot(table.n, table.frequency_hz, "o", label="spanfe (clamped beam)")
    ax1.plot(table.n, string_hz, "-", label="taut string n/(2L)·√(T/m)")
    ax1.set_xlabel("mode rank n")
    ax1.set_ylabel("frequency [Hz]")
    ax1.legend()
    for mode in list(table)[:3]:
        ax2.plot(table.stations_m, mode.shape, label=f"mode {mode.n}, {mode.frequency_hz:.3f} Hz")
    ax2.set_xlabel("x [m]")
    ax2.set_ylabel("w / max w")
    ax2.legend(loc="upper right")
    fig.suptitle(model.name)
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"plot written to {args.out}")


if __name__ == "__main__":
    main()
