"""Python results equal the CLI's JSON for the shipped models: the same library calls, so
the comparisons are exact (==), not within a tolerance."""

import numpy as np
import pytest

import spanfe

BENCH = "models/bench-final.toml"
ROBOT = "models/bench-final-robot.toml"
GRAVITY = "models/bench-final-gravity.toml"


def as_list(a):
    """A numpy array as the Python floats JSON parses to (float64 → float is exact)."""
    return np.asarray(a).tolist()


@pytest.mark.parametrize(
    "path, python_args, cli_args",
    [
        (BENCH, {"count": 12}, ["--count", "12"]),
        (ROBOT, {"count": 8}, ["--count", "8"]),
        (GRAVITY, {"count": 6}, ["--count", "6"]),
        ("models/drake-300m.toml", {"band": (3, 20)}, ["--band", "3:20"]),
        (BENCH, {"count": 5, "solver": "dense"}, ["--count", "5", "--solver", "dense"]),
    ],
)
def test_modes_equal_cli(cli, path, python_args, cli_args):
    ours = spanfe.Model.from_toml(path).modes(**python_args)
    theirs = cli("modes", path, *cli_args)
    assert ours.to_dict() == theirs
    assert as_list(ours.frequency_hz) == [m["frequency_hz"] for m in theirs["modes"]]
    assert as_list(ours.n) == [m["n"] for m in theirs["modes"]]
    assert as_list(ours.modal_mass_kg) == [m["modal_mass_kg"] for m in theirs["modes"]]
    assert ours.certificate == theirs["certificate"]
    for mode, row in zip(ours, theirs["modes"]):
        assert as_list(mode.nodes_m) == row["nodes_m"]
        assert as_list(mode.antinodes_m) == row["antinodes_m"]
        assert as_list(mode.loop_lengths_m) == row["loop_lengths_m"]
        assert mode.string_hz == row["string_hz"] and mode.beam_hz == row["beam_hz"]
        assert mode.attachments == row["attachments"]


def test_static_equals_cli(cli):
    ours = spanfe.Model.from_toml(GRAVITY).static(stations=51)
    theirs = cli("static", GRAVITY, "--stations", "51")
    for key in ["x_m", "sag_m", "slope", "tension_n"]:
        assert as_list(getattr(ours, key)) == theirs[key], key
    for key in [
        "midspan_sag_m",
        "max_sag_m",
        "max_sag_position_m",
        "sag_to_span",
        "horizontal_tension_n",
        "max_tension_n",
        "weight_n",
        "unstretched_length_m",
        "arc_length_m",
        "axial_rigidity_n",
        "irvine_lambda_squared",
    ]:
        assert getattr(ours, key) == theirs[key], key
    assert ours.attachments == theirs["attachments"]
    assert ours.reactions == theirs["reactions"]
    assert ours.iterations == theirs["solver"]["iterations"]
    assert ours.catenary_midspan_sag_m == theirs["bare_conductor"]["catenary_midspan_sag_m"]


@pytest.mark.parametrize("path", [ROBOT, GRAVITY + "+force"])
def test_harmonic_equals_cli(cli, tmp_path, path):
    if path.endswith("+force"):
        # the sagged bench with a shaker: the in-plane response about the static state
        model = spanfe.Model.from_toml(GRAVITY).with_force(3.66, 1.0, 4.67)
        path = str(tmp_path / "gravity-force.toml")
        with open(path, "w") as f:
            f.write(model.to_toml())
        model = spanfe.Model.from_toml(path)
    else:
        model = spanfe.Model.from_toml(path)
    ours = model.harmonic(frequency=32.0 if path == ROBOT else 4.67, stations=41)
    theirs = cli("harmonic", path, "--frequency", str(ours.frequency_hz), "--stations", "41")
    assert as_list(ours.x_m) == theirs["x_m"]
    for key in ["amplitude_m", "phase_rad", "rms_displacement_m", "rms_acceleration_m_s2"]:
        assert as_list(getattr(ours, key)) == theirs[key], key
    for key in [
        "frequency_hz",
        "omega_rad_s",
        "input_power_w",
        "conductor_power_w",
        "absorber_power_total_w",
        "dissipated_power_w",
    ]:
        assert getattr(ours, key) == theirs[key], key
    assert ours.attachments == theirs["attachments"]
    assert ours.damping == theirs["damping"]["description"]
    assert ours.elements == theirs["mesh"]["elements"] and ours.dofs == theirs["mesh"]["dofs"]
    # numpy's |z| is another formula than the engine's: equal to rounding, not to the bit
    assert np.abs(ours.displacement_m) == pytest.approx(theirs["amplitude_m"], rel=1e-15)


def test_sweep_equals_cli(cli):
    # 151 frequencies: more than one chunk between the checks for Ctrl-C
    ours = spanfe.Model.from_toml(ROBOT).sweep(10.0, 25.0, 0.1, probes=[1.83, 3.66])
    theirs = cli(
        "sweep", ROBOT, "--from", "10", "--to", "25", "--step", "0.1",
        "--probe", "1.83", "--probe", "3.66",
    )
    assert as_list(ours.frequencies_hz) == theirs["frequencies_hz"]
    for j, probe in enumerate(theirs["probes"]):
        assert ours.probes_m[j] == probe["position_m"]
        assert as_list(ours.amplitude_m[:, j]) == probe["amplitude_m"]
        assert as_list(ours.phase_rad[:, j]) == probe["phase_rad"]
    a = theirs["attachments"][0]
    assert as_list(ours.attachment_amplitude_m[:, 0]) == a["amplitude_m"]
    assert as_list(ours.absorber_amplitude_m[:, 0]) == a["absorber_amplitude_m"]
    assert as_list(ours.absorber_power_w[:, 0]) == a["absorber_power_w"]
    assert as_list(ours.input_power_w) == theirs["input_power_w"]


def test_transient_equals_cli(cli):
    model = spanfe.Model.from_toml(ROBOT)
    ours = model.transient(1.0, probes=[1.83], scheme="generalized-alpha", rho_inf=0.8)
    theirs = cli(
        "transient", ROBOT, "--duration", "1", "--probe", "1.83",
        "--scheme", "generalized-alpha", "--rho-inf", "0.8",
    )
    assert ours.dt_s == theirs["dt_s"] and ours.steps == theirs["steps"]
    assert ours.scheme == theirs["scheme"]["name"]
    assert as_list(ours.time_s) == theirs["time_s"]
    probe = theirs["probes"][0]
    assert as_list(ours.displacement_m[:, 0]) == probe["displacement_m"]
    assert as_list(ours.velocity_m_s[:, 0]) == probe["velocity_m_s"]
    assert as_list(ours.acceleration_m_s2[:, 0]) == probe["acceleration_m_s2"]
    assert ours.rms_displacement_m[0] == probe["rms_displacement_m"]
    for key in ["kinetic_j", "strain_j", "input_work_j", "dissipated_j", "residual_j"]:
        assert as_list(ours.energy[key]) == theirs["energy"][key], key
    assert as_list(ours.profile_rms_m) == theirs["rms_profile"]["rms_m"]
    device = theirs["attachments"][0]
    assert as_list(ours.attachments[0]["absorber_stroke_m"]) == device["absorber_stroke_m"]
    assert ours.warnings == theirs["warnings"]


def test_track_equals_cli(cli):
    ours = spanfe.Model.from_toml(ROBOT).track(start=1.0, noise=0.5, seed=7)
    theirs = cli("track", ROBOT, "--start", "1.0", "--noise", "0.5", "--seed", "7")
    assert [r.strategy for r in ours] == [r["strategy"] for r in theirs["runs"]]
    for run, doc in zip(ours, theirs["runs"]):
        for key in [
            "final_m", "converged", "distance_m", "time_s", "local_maximum_m",
            "error_to_local_maximum_m", "quietest_position_m", "frequency_hz", "start_m",
        ]:
            assert getattr(run, key) == doc[key], key
        assert as_list(run.path_position_m) == [p["position_m"] for p in doc["path"]]
        assert as_list(run.path_g_rms_m_s2) == [p["g_rms_m_s2"] for p in doc["path"]]
        assert run.decisions == [p["decision"] for p in doc["path"]]


@pytest.mark.parametrize("path", ["studies/table-2.3.toml", "studies/figure-2.20.toml"])
def test_study_equals_cli(cli, path):
    ours = spanfe.study(path)
    theirs = cli("study", path)
    assert ours.to_dict() == theirs
    assert ours.columns == theirs["columns"]
    # the rows keep full precision; the JSON rounds to 10 significant digits
    for row, doc in zip(ours.rows, theirs["rows"]):
        for key, value in doc.items():
            mine = row[key]
            if isinstance(value, float):
                assert mine == pytest.approx(value, rel=1e-9, abs=1e-300), key
            elif isinstance(value, list):
                assert mine == pytest.approx(value, rel=1e-9), key
            else:
                assert mine == value, key


def test_study_shards_join_to_the_whole():
    whole = spanfe.study("studies/table-2.3.toml")
    parts = [spanfe.study("studies/table-2.3.toml", shard=(k, 2)) for k in (1, 2)]
    rows = sorted(parts[0].rows + parts[1].rows, key=lambda r: r["index"])
    assert rows == whole.rows


def test_fit_equals_cli(cli):
    measured = "validation/table-2.5-fitted/measured.toml"
    ours = spanfe.fit(spanfe.Model.from_toml(BENCH), measured)
    theirs = cli("fit", BENCH, "--measured", measured)
    for p, doc in zip(ours.parameters, theirs["parameters"]):
        for key in doc:
            assert p[key] == doc[key], key
    assert as_list(ours.fitted_hz) == [m["fitted_hz"] for m in theirs["modes"]]
    assert as_list(ours.model_hz) == [m["model_hz"] for m in theirs["modes"]]
    assert ours.rms_relative_difference_fitted == theirs["rms_relative_difference_fitted"]
    assert ours.iterations == theirs["iterations"] and ours.fe_solves == theirs["fe_solves"]
    assert ours.correlation == theirs["correlation"]


def test_fit_from_numbers_equals_fit_from_file():
    # the file's five frequencies given as a list, a dict and (n, f) pairs: the same fit
    model = spanfe.Model.from_toml(BENCH)
    from_file = spanfe.fit(model, "validation/table-2.5-fitted/measured.toml")
    measured = as_list(from_file.measured_hz)
    for given in [measured, dict(enumerate(measured, 1)), list(enumerate(measured, 1))]:
        fit = spanfe.fit(model, given)
        assert fit.values == from_file.values
        assert fit.sigmas == from_file.sigmas
    # the fitted model carries the fitted values, and its modes are the fit's frequencies
    # (written with 7 significant digits, as `spanfe fit --write` writes them)
    fitted = from_file.fitted_model
    assert fitted.tension_n == pytest.approx(from_file.values["tension"], rel=5e-7)
    assert fitted.flexural_rigidity_nm2 == pytest.approx(
        from_file.values["flexural_rigidity"], rel=5e-7
    )
    assert fitted.modes(count=5).frequency_hz == pytest.approx(from_file.fitted_hz, rel=1e-6)


def test_moving_robot_transient_equals_cli(cli, tmp_path):
    # a robot driving along the span during the run, built from Python and written out
    model = (
        spanfe.Model.from_toml(BENCH)
        .replace(damping={"modal_ratio": 0.001})
        .with_attachment(1.0, mass=0.404, name="robot",
                         absorber={"mass": 0.281, "stiffness": 1000.0, "damping": 0.1},
                         motion={"speed": 0.5, "to": 1.4})
        .with_force(3.66, 17.0, 32.0)
    )
    path = tmp_path / "moving.toml"
    path.write_text(model.to_toml())
    ours = spanfe.Model.from_toml(str(path)).transient(1.0, probes=[3.0])
    theirs = cli("transient", str(path), "--duration", "1", "--probe", "3.0")
    device = theirs["attachments"][0]
    assert device["moving"] and ours.attachments[0]["moving"]
    assert as_list(ours.attachments[0]["position_m"]) == device["position_m"]
    assert as_list(ours.attachments[0]["conductor_m"]) == device["conductor_m"]
    assert as_list(ours.displacement_m[:, 0]) == theirs["probes"][0]["displacement_m"]
    # and the model used in memory, never written, gives the same run
    direct = model.transient(1.0, probes=[3.0])
    assert as_list(direct.displacement_m) == as_list(ours.displacement_m)
