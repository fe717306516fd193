"""The documented shapes, dtypes and units of the results, checked against closed forms
computed here (not against the engine's own formula columns)."""

import math

import numpy as np
import pytest

import spanfe

BENCH = "models/bench-final.toml"
ROBOT = "models/bench-final-robot.toml"


def pinned_beam_hz(n, length, tension, ei, m):
    """Natural frequency of a pinned–pinned tensioned Euler–Bernoulli beam (Hz)."""
    k = n * math.pi / length
    return math.sqrt((ei * k**4 + tension * k**2) / m) / (2 * math.pi)


def test_modes_arrays_and_closed_form():
    bench = spanfe.Model.from_toml(BENCH)
    # 241 stations: every antinode of modes 1–6, at L(2k − 1)/(2n), is a station
    r = bench.modes(count=6, shapes=True, stations=241)
    assert r.frequency_hz.shape == (6,) and r.frequency_hz.dtype == np.float64
    assert r.n.dtype == np.int64 and r.n.tolist() == [1, 2, 3, 4, 5, 6]
    assert np.all(np.diff(r.frequency_hz) > 0)
    assert r.omega_rad_s == pytest.approx(2 * np.pi * r.frequency_hz, rel=1e-15)
    exact = [
        pinned_beam_hz(n, bench.length_m, bench.tension_n, bench.flexural_rigidity_nm2,
                       bench.mass_per_length_kg_m)
        for n in range(1, 7)
    ]
    # the automatic mesh's target error is 1e-7 (README); 1e-6 leaves a margin, no more
    assert r.frequency_hz == pytest.approx(exact, rel=1e-6)
    # shapes: (modes, stations), supports included, unit peak, nodes at k L / n
    assert r.stations_m.shape == (241,) and r.shapes.shape == (6, 241)
    assert r.stations_m[0] == 0.0 and r.stations_m[-1] == pytest.approx(bench.length_m)
    assert np.max(r.shapes, axis=1) == pytest.approx(np.ones(6), abs=1e-9)
    assert np.abs(r.shapes[:, [0, -1]]).max() < 1e-12
    for mode in r:
        n = mode.n
        assert mode.loops == n and len(mode.loop_lengths_m) == n
        # (the default quintic's shape converges as h⁶ on a mesh sized for its frequencies'
        # h⁸: nodes within 1.5e-9 m of k L / n)
        assert mode.nodes_m == pytest.approx(
            [bench.length_m * k / n for k in range(1, n)], abs=1e-8)
        assert mode.loop_lengths_m.sum() == pytest.approx(bench.length_m, rel=1e-12)
        # modal mass of a unit-peak sine: m L / 2
        assert mode.modal_mass_kg == pytest.approx(bench.span_mass_kg / 2, rel=1e-5)
    assert r.certificate["certified"] and r.certificate["returned"] == 6
    frame = r.to_pandas()
    assert list(frame["n"]) == [1, 2, 3, 4, 5, 6] and len(frame.columns) == 12


def test_band_returns_every_mode_in_it():
    r = spanfe.Model.from_toml(BENCH).modes(band=(10.0, 40.0))
    assert np.all((r.frequency_hz >= 10.0) & (r.frequency_hz <= 40.0))
    c = r.certificate
    assert c["band_hz"] == [10.0, 40.0]
    assert c["returned"] == c["expected"] == c["modes_below_top"] - c["modes_below_band"]
    assert r.n.tolist() == list(range(c["modes_below_band"] + 1, c["modes_below_top"] + 1))


def test_harmonic_units():
    h = spanfe.Model.from_toml(ROBOT).harmonic(32.0, stations=11)
    assert h.x_m.shape == h.amplitude_m.shape == h.displacement_m.shape == (11,)
    assert h.displacement_m.dtype == np.complex128
    assert h.amplitude_m == pytest.approx(np.abs(h.displacement_m), rel=1e-15)
    assert h.phase_rad == pytest.approx(np.angle(h.displacement_m), abs=1e-15)
    assert h.rms_displacement_m == pytest.approx(h.amplitude_m / math.sqrt(2), rel=1e-15)
    assert h.rms_acceleration_m_s2 == pytest.approx(
        h.omega_rad_s**2 * h.rms_displacement_m, rel=1e-14)
    assert h.omega_rad_s == pytest.approx(2 * math.pi * 32.0, rel=1e-15)
    # power balance: what the shaker puts in, conductor and absorber take out
    assert h.dissipated_power_w == pytest.approx(h.input_power_w, rel=1e-9)
    assert h.dissipated_power_w == pytest.approx(
        h.conductor_power_w + h.absorber_power_total_w, rel=1e-14)
    assert h.amplitude_m[0] == 0.0 and h.amplitude_m[-1] == pytest.approx(0.0, abs=1e-15)
    assert len(h.to_pandas()) == 11


def test_sweep_shapes_and_the_single_solve():
    robot = spanfe.Model.from_toml(ROBOT)
    s = robot.sweep(20.0, 21.0, 0.25, probes=[1.0, 2.0, 3.0])
    assert s.frequencies_hz.tolist() == [20.0, 20.25, 20.5, 20.75, 21.0]
    assert s.amplitude_m.shape == s.phase_rad.shape == s.response_m.shape == (5, 3)
    assert s.attachment_amplitude_m.shape == s.absorber_power_w.shape == (5, 1)
    assert s.input_power_w.shape == (5,)
    assert list(s.to_pandas().columns)[:3] == [
        "frequency_hz", "probe_1_amplitude_m", "probe_1_phase_rad"]
    # a sweep point is the harmonic solve at that frequency; the meshes differ (each is
    # designed for its own highest frequency), within the mesh tolerance of 1e-7
    h = robot.harmonic(20.5, stations=2)
    assert s.attachment_amplitude_m[2, 0] == pytest.approx(
        h.attachments[0]["amplitude_m"], rel=1e-7)


def test_transient_shapes_and_energy():
    robot = spanfe.Model.from_toml(ROBOT)
    t = robot.transient(0.5, probes=[1.0, 3.66])
    steps = len(t.time_s)
    assert t.displacement_m.shape == t.velocity_m_s.shape == (steps, 2)
    assert t.time_s[0] == 0.0 and t.time_s[-1] == pytest.approx(t.steps * t.dt_s)
    assert np.all(t.displacement_m[0] == 0.0)      # from rest
    e = t.energy
    balance = e["input_work_j"] - e["dissipated_j"] - e["kinetic_j"] - e["strain_j"]
    assert e["residual_j"] == pytest.approx(balance, abs=1e-12 * e["input_work_j"].max())
    assert np.abs(e["residual_j"]).max() < 1e-6 * e["input_work_j"].max()
    assert t.profile_rms_m.shape == t.profile_x_m.shape
    assert len(t.to_pandas()) == steps


def test_static_profile_shapes():
    s = spanfe.Model.from_toml("models/bench-final-gravity.toml").static(stations=21)
    assert s.x_m.shape == s.sag_m.shape == s.tension_n.shape == (21,)
    assert s.sag_m[10] == s.midspan_sag_m
    assert s.max_sag_m == pytest.approx(s.midspan_sag_m, rel=1e-9)
    assert s.reactions["left"]["vertical_n"] + s.reactions["right"]["vertical_n"] == (
        pytest.approx(s.weight_n, rel=1e-9))
    assert len(s.to_pandas()) == 21


def test_static_sag_tends_to_the_catenary_as_ei_vanishes():
    # at a held H the sag of a cable is the catenary's; bending stiffness lowers it by an
    # amount proportional to EI (the catenary here is computed independently of the solve)
    gravity = spanfe.Model.from_toml("models/bench-final-gravity.toml")
    gaps = []
    for ei in (1e-1, 1e-2, 1e-3):
        s = gravity.replace(flexural_rigidity=ei).static()
        m, g, L, H = (gravity.mass_per_length_kg_m, s.g_m_s2, gravity.length_m,
                      gravity.tension_n)
        catenary = H / (m * g) * (math.cosh(m * g * L / (2 * H)) - 1)
        assert s.catenary_midspan_sag_m == pytest.approx(catenary, rel=1e-12)
        gaps.append(1 - s.midspan_sag_m / catenary)
    assert gaps[-1] == pytest.approx(0, abs=1e-6)
    assert gaps[0] / gaps[1] == pytest.approx(10, rel=0.05)
    assert gaps[1] / gaps[2] == pytest.approx(10, rel=0.05)
