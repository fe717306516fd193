"""Models from files, text and dicts, and changed from Python, are the models the CLI reads."""

import math
import threading

import pytest

import spanfe

BENCH = "models/bench-final.toml"


def test_path_text_and_dict_give_the_same_model():
    from_path = spanfe.Model.from_toml(BENCH)
    text = open(BENCH).read()
    from_text = spanfe.Model.from_toml(text, source=BENCH)
    from_dict = spanfe.Model.from_dict(from_path.to_dict(), source=BENCH)
    import pathlib

    from_pathlike = spanfe.Model.from_toml(pathlib.Path(BENCH))
    reference = from_path.modes(count=6).to_dict()
    for other in (from_text, from_dict, from_pathlike):
        assert other.modes(count=6).to_dict() == reference
    # and the TOML written back reads as the same model
    assert spanfe.Model.from_toml(from_path.to_toml(), source=BENCH).modes(
        count=6).to_dict() == reference


def test_replace_tension_of_a_string_scales_frequencies_as_its_root():
    # EI = 0: a taut string, f_n = n/(2L)·√(T/m); four times the tension doubles every f
    string = spanfe.Model.from_toml(BENCH).replace(flexural_rigidity=0.0)
    tighter = string.replace(tension=4 * string.tension_n)
    assert tighter.tension_n == 4 * 872.0 and string.tension_n == 872.0   # immutable
    f1 = string.modes(count=5).frequency_hz
    f4 = tighter.modes(count=5).frequency_hz
    assert f4 == pytest.approx(2 * f1, rel=1e-9)
    exact = [n / (2 * 7.32) * math.sqrt(872.0 / 0.3493) for n in range(1, 6)]
    assert f1 == pytest.approx(exact, rel=1e-7)


def test_replace_none_removes_a_key():
    bench = spanfe.Model.from_toml(BENCH)
    string = bench.replace(flexural_rigidity=0.0)
    back = string.replace(flexural_rigidity=None)   # back to E·π·D⁴/64
    assert back.flexural_rigidity_nm2 == bench.flexural_rigidity_nm2
    assert math.isclose(bench.flexural_rigidity_nm2, 71e9 * math.pi * 0.0144**4 / 64,
                        rel_tol=1e-15)
    damped = bench.replace(damping={"modal_ratio": 0.01}, left="clamped", name="variant")
    assert (damped.left, damped.name) == ("clamped", "variant")
    assert damped.replace(damping=None).to_dict().get("damping") is None


def test_a_mass_at_midspan_leaves_the_even_modes_and_lowers_the_odd():
    bench = spanfe.Model.from_toml(BENCH)
    loaded = bench.with_attachment(position=3.66, mass=0.383, name="mass")
    assert len(loaded.attachments) == 1 and bench.attachments == []
    f0 = bench.modes(count=4).frequency_hz
    f = loaded.modes(count=4).frequency_hz
    # midspan is a node of modes 2 and 4: unchanged to the mesh tolerance
    assert f[1] == pytest.approx(f0[1], rel=1e-7) and f[3] == pytest.approx(f0[3], rel=1e-7)
    assert f[0] < f0[0] and f[2] < f0[2]


def test_with_attachment_and_force_equal_the_file_they_describe(tmp_path):
    robot_file = "models/bench-final-robot.toml"
    from_file = spanfe.Model.from_toml(robot_file)
    built = (
        spanfe.Model.from_toml(BENCH)
        .replace(damping={"modal_ratio": 0.001}, name=from_file.name)
        .with_attachment(1.3725, mass=0.404, name="robot",
                         absorber={"mass": 0.281, "stiffness": 1000.0, "damping": 0.1})
        .with_force(3.66, 17.0, 32.0)
    )
    a = built.harmonic(32.0, stations=21)
    b = from_file.harmonic(32.0, stations=21)
    assert a.amplitude_m.tolist() == b.amplitude_m.tolist()
    assert a.attachments == b.attachments


def test_numpy_values_are_accepted():
    np = pytest.importorskip("numpy")
    bench = spanfe.Model.from_toml(BENCH)
    m = bench.replace(tension=np.float64(900.0)).with_attachment(np.float32(2.0), mass=np.int64(1))
    assert m.tension_n == 900.0 and m.attachments[0]["position"] == 2.0


def test_solves_release_the_gil():
    # a solve in a thread while this thread keeps running Python: with the GIL held by the
    # solve, this loop would stall for the whole solve; released, it never stalls long
    import time

    robot = spanfe.Model.from_toml("models/bench-final-robot.toml")
    span = {}

    def work():
        t0 = time.perf_counter()
        robot.transient(20.0, probes=[1.83])   # about 60 000 steps: a tenth of a second or more
        span["solve"] = (t0, time.perf_counter())

    worker = threading.Thread(target=work)
    stalls = []   # (end, length) of every pause of this loop longer than a millisecond
    worker.start()
    last = time.perf_counter()
    while worker.is_alive():
        now = time.perf_counter()
        if now - last > 1e-3:
            stalls.append((now, now - last))
        last = now
    worker.join()
    t0, t1 = span["solve"]
    assert t1 - t0 > 0.05, "the solve is too short to tell"
    # the part of each stall that fell inside the solve
    during = [min(end, t1) - max(end - length, t0) for end, length in stalls]
    assert max(during, default=0.0) < 0.5 * (t1 - t0)


def test_threads_give_what_one_thread_gives():
    robot = spanfe.Model.from_toml("models/bench-final-robot.toml")
    results = {}

    def work(key):
        results[key] = robot.sweep(10.0, 20.0, 0.05).amplitude_m.tolist()

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results[0] == results[1] == robot.sweep(10.0, 20.0, 0.05).amplitude_m.tolist()


def test_reprs_summarise():
    bench = spanfe.Model.from_toml(BENCH)
    assert "L = 7.32 m" in repr(bench) and "pinned–pinned" in repr(bench)
    r = bench.modes(count=3)
    assert "3 mode(s)" in repr(r) and "certified" in repr(r)
    assert repr(r[0]).startswith("Mode(n=1, frequency_hz=3.46")


def test_ctrl_c_stops_a_long_sweep():
    # SIGINT arrives about 20 chunks into a sweep of 312: the sweep checks for it between
    # chunks and raises KeyboardInterrupt long before it would have finished (the delay
    # follows the measured chunk time, so a faster engine still sees the signal mid-sweep)
    import _thread
    import time

    robot = spanfe.Model.from_toml("models/bench-final-robot.toml")
    t0 = time.perf_counter()
    robot.sweep(10.0, 10.0 + 639 * 0.001, 0.001)           # 640 frequencies: 10 chunks
    per_chunk = (time.perf_counter() - t0) / 10
    delay = 20 * per_chunk
    timer = threading.Timer(delay, _thread.interrupt_main)
    timer.start()
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        robot.sweep(10.0, 10.0 + 19967 * 0.001, 0.001)     # 19 968 frequencies: 312 chunks
    elapsed = time.perf_counter() - t0
    timer.join()
    assert elapsed < delay + 100 * per_chunk
