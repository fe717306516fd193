"""Bad input raises spanfe.InputError with the CLI's one-line `file: key: reason`; a failed
solve raises spanfe.SolveError; neither is a panic or a silent default."""

import sys

import pytest

import spanfe

BENCH = "models/bench-final.toml"


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return str(path)




@pytest.mark.parametrize(
    "change",
    [
        ("tension = 872.0", "tension = -872.0"),          # out of range
        ("tension = 872.0", 'tension = "high"'),           # wrong type
        ("[supports]", "[supports]\nmiddle = 1"),          # unknown key
        ('left = "pinned"', 'left = "glued"'),             # bad word
        ("length = 7.32", "length = 7.32 +"),              # TOML syntax error
    ],
)
def test_model_file_errors_match_the_cli(tmp_path, cli_error, change):
    text = open(BENCH).read()
    assert change[0] in text
    path = write(tmp_path, "bad.toml", text.replace(change[0], change[1], 1))
    code, message = cli_error("modes", path)
    assert code == 2
    with pytest.raises(spanfe.InputError) as e:
        spanfe.Model.from_toml(path)
    assert str(e.value) == message
    assert e.value.file.startswith(path)
    # an InputError is also a ValueError, for code that catches the built-in
    assert isinstance(e.value, ValueError)


def test_error_parts_are_attributes(tmp_path):
    text = open(BENCH).read().replace("tension = 872.0", "tension = -872.0")
    path = write(tmp_path, "neg.toml", text)
    with pytest.raises(spanfe.InputError) as e:
        spanfe.Model.from_toml(path)
    assert (e.value.file, e.value.key) == (path, "conductor.tension")
    assert str(e.value) == f"{path}: conductor.tension: {e.value.reason}"


def test_missing_file_is_an_input_error(cli_error):
    code, message = cli_error("modes", "models/no-such-model.toml")
    with pytest.raises(spanfe.InputError) as e:
        spanfe.Model.from_toml("models/no-such-model.toml")
    assert code == 2 and str(e.value) == message


def test_text_dict_and_replace_name_the_key():
    bench = spanfe.Model.from_toml(BENCH)
    with pytest.raises(spanfe.InputError, match=r"^models/bench-final.toml: conductor.tension: "):
        bench.replace(tension=-1.0)
    with pytest.raises(spanfe.InputError, match=r"^<dict>: conductor.tension: "):
        d = bench.to_dict()
        d["conductor"]["tension"] = -5.0
        spanfe.Model.from_dict(d)
    with pytest.raises(spanfe.InputError, match=r"^<dict>: conductor.length: expected a number"):
        d = bench.to_dict()
        d["conductor"]["length"] = object()
        spanfe.Model.from_dict(d)
    with pytest.raises(spanfe.InputError, match=r"^note: conductor: missing"):
        spanfe.Model.from_toml("name = 'x'\n", source="note")
    with pytest.raises(spanfe.InputError, match=r"attachments\[1\].position"):
        bench.with_attachment(position=9.0, mass=0.1)   # outside the 7.32 m span
    with pytest.raises(spanfe.InputError, match=r"^arguments: colour: unknown"):
        bench.replace(colour="red")


@pytest.mark.parametrize(
    "call, key",
    [
        (lambda m: m.modes(count=0), "count"),
        (lambda m: m.modes(count=3, band=(1, 2)), "band"),
        (lambda m: m.modes(band=(5, 1)), "band"),
        (lambda m: m.modes(solver="magic"), "solver"),
        (lambda m: m.harmonic(), "forces"),        # the bare bench has no forces
        (lambda m: m.static(), "gravity"),         # nor gravity
        (lambda m: m.transient(-1.0), "duration"),
        (lambda m: m.with_force(3.66, 1.0, 10.0).sweep(10, 5, 1), "f1"),
        (lambda m: m.with_force(3.66, 1.0, 10.0).sweep(1, 5, 1, probes=[8.0]), "probes"),
        (lambda m: m.with_force(3.66, 1.0, 10.0).transient(1.0, scheme="euler"), "scheme"),
        (lambda m: m.track(), "attachments"),      # no robot on the bare bench
        (lambda m: spanfe.fit(m, [3.9], parameters=["mass"]), "parameters"),
    ],
)
def test_bad_arguments_raise_input_errors(call, key):
    with pytest.raises(spanfe.InputError) as e:
        call(spanfe.Model.from_toml(BENCH))
    assert key in e.value.key, str(e.value)
    assert "\n" not in str(e.value)


def test_same_argument_error_as_the_cli(cli_error):
    # the CLI names its option, Python its argument; the reason is the same words
    code, message = cli_error("modes", BENCH, "--band", "5:1")
    assert code == 2 and message.startswith("command line: --band: expected")
    with pytest.raises(spanfe.InputError, match=r"^arguments: band: expected"):
        spanfe.Model.from_toml(BENCH).modes(band=(5, 1))


def test_failed_solve_raises_solve_error(tmp_path, cli_error):
    # a fixed mesh of 8 elements has 16 unknowns: 40 modes cannot exist
    text = open(BENCH).read() + "\n[mesh]\nelements = 8\n"
    path = write(tmp_path, "coarse.toml", text)
    code, message = cli_error("modes", path, "--count", "40")
    assert code == 1
    with pytest.raises(spanfe.SolveError) as e:
        spanfe.Model.from_toml(path).modes(count=40)
    assert str(e.value) == message
    assert isinstance(e.value, RuntimeError) and "unknowns" in e.value.reason


def test_to_pandas_without_pandas_says_so(monkeypatch):
    table = spanfe.Model.from_toml(BENCH).modes(count=2)
    monkeypatch.setitem(sys.modules, "pandas", None)   # `import pandas` now fails
    with pytest.raises(ImportError, match="pip install pandas"):
        table.to_pandas()
