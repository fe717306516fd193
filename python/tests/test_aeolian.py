"""Model.aeolian() equals `spanfe aeolian --format json`: the same library call, so the
comparisons are exact (==). A short Drake line keeps it quick: taut with a Z5 Stockbridge
damper (bare and dampers curves, with a life), and sagged under gravity."""

import pytest

import spanfe

LINE = """
name = "Drake, 40 m, Z5 damper"
[conductor]
length = 40.0
mass_per_length = 1.628
tension = 28000.0
diameter = 0.02814
flexural_rigidity = 1500.0
axial_rigidity = 3.5e7
[supports]
left = "clamped"
right = "clamped"
{extra}
[aeolian]
wind_speeds = {{ from = 1.0, to = 4.0, step = 0.5 }}
rated_tensile_strength = 140e3
limit_curvature_coefficient = 0.1407
flexural_rigidity_max = 1500.0
outer_wire_diameter = 0.00444
outer_wire_modulus = 69e9
fatigue_class = "multi"
weibull_shape = 2.0
weibull_scale = 4.0
"""

Z5 = """
[[attachments]]
name = "z5"
position = 1.0
stockbridge = { clamp_mass = 0.3532, arms = [
  { length = 0.157, messenger_flexural_rigidity = 4.903, loss_factor = 0.1334, messenger_mass_per_length = 0.7683, mass = 0.8633, rotary_inertia = 1.815e-3, cg_offset = 0.02 },
  { length = 0.113, messenger_flexural_rigidity = 4.903, loss_factor = 0.1334, messenger_mass_per_length = 0.7683, mass = 0.7652, rotary_inertia = 9.614e-4, cg_offset = 0.01 },
] }
"""

COLUMNS = [
    "wind_speed_m_s",
    "strouhal_hz",
    "frequency_hz",
    "n",
    "y_max_m",
    "y_max_over_d",
    "wind_power_w",
    "self_damping_power_w",
    "device_power_w",
    "y_b_m",
    "clamp_strain_microstrain",
    "clamp_stress_mpa",
    "poffenberger_swart_mpa",
    "strain_pp_over_150",
    "stress_over_endurance_limit",
    "stress_over_safe_border_5e8",
]


@pytest.mark.parametrize(
    "extra, names",
    [(Z5, ["bare", "dampers"]), ("[gravity]\ng = 9.81\n", ["bare"])],
    ids=["taut-with-damper", "sagged"],
)
def test_aeolian_equals_cli(cli, tmp_path, extra, names):
    path = tmp_path / "line.toml"
    path.write_text(LINE.format(extra=extra))
    ours = spanfe.Model.from_toml(str(path)).aeolian()
    theirs = cli("aeolian", str(path))
    assert ours.to_dict() == theirs
    assert [c.name for c in ours.configurations] == names
    assert len(ours) == len(names)
    for c in theirs["configurations"]:
        curve = ours[c["name"]]
        assert len(curve) == 7
        for key in COLUMNS:
            assert getattr(curve, key).tolist() == [r[key] for r in c["rows"]], key
        assert curve.wind_curve_in_range == [r["wind_curve_in_range"] for r in c["rows"]]
        assert curve.robot_position_m == [r["robot_position_m"] for r in c["rows"]]
        assert curve.rows == c["rows"]
        assert curve.life_years == c["life_years"] and curve.life_years > 0
        assert curve.damage_per_year == c["damage_per_year"]
    with pytest.raises(KeyError):
        ours["robot"]


def test_aeolian_without_its_table_is_an_input_error():
    with pytest.raises(spanfe.InputError) as e:
        spanfe.Model.from_toml("models/drake-300m.toml").aeolian()
    assert e.value.key == "aeolian"
