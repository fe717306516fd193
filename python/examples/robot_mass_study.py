"""What the robot's mass does to the final bench's modes and response, into pandas.

Two ways: a loop in Python over `Model.with_attachment`, and the shipped study file
studies/bench-final-masses.toml run by `spanfe.study` (the same engine as `spanfe study`).
Run:  python robot_mass_study.py
"""

import pathlib

import pandas as pd

import spanfe

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    bench = spanfe.Model.from_toml(ROOT / "models" / "bench-final.toml")
    shaken = bench.replace(damping={"modal_ratio": 0.001}).with_force(3.66, 17.0, 32.0)
    bare = bench.modes(count=8).frequency_hz

    rows = []
    for mass in [0.05, 0.1, 0.2, 0.404, 0.6, 0.8]:      # kg, rigidly carried (> 0)
        robot = shaken.with_attachment(1.3725, mass=mass, name="robot",
                                       absorber={"mass": 0.281, "stiffness": 1000.0,
                                                 "damping": 0.1})
        modes = robot.modes(count=8)
        steady = robot.harmonic(32.0)
        at_robot = steady.attachments[0]
        row = {"robot_mass_kg": mass}
        for n, (f, f0) in enumerate(zip(modes.frequency_hz, bare), 1):
            row[f"f{n}_hz"] = f
            row[f"shift{n}_pct"] = 100 * (f / f0 - 1)
        row["rms_acc_at_robot_m_s2"] = at_robot["rms_acceleration_m_s2"]
        row["absorber_power_w"] = at_robot["absorber_power_w"]
        row["input_power_w"] = steady.input_power_w
        rows.append(row)
    frame = pd.DataFrame(rows)
    print("robot at 1.3725 m (absorber 0.281 kg, 1000 N/m, 0.1 N s/m), shaker 17 N at 32 Hz")
    print(frame[["robot_mass_kg", "f1_hz", "f7_hz", "f8_hz", "shift8_pct",
                 "rms_acc_at_robot_m_s2", "absorber_power_w"]].to_string(index=False))

    study = spanfe.study(ROOT / "studies" / "bench-final-masses.toml")
    print(study)
    table = study.to_pandas()
    pivot = table.pivot_table(index="position_m", columns="mass_kg", values="shift4_hz")
    print("shift of mode 4 [Hz] by mass (columns, kg) at the antinodes of mode 4 (rows, m):")
    print(pivot.to_string(float_format=lambda x: f"{x:+.4f}"))
    return frame, table


if __name__ == "__main__":
    main()
