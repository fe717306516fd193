"""Times the best scipy route on spanfe's own matrices, beside spanfe, in one run.

    python3 benches/compare_scipy.py [--tolerance 1e-4]

For each element (the default, which is the quintic on this span, and the cubic), exports K
and M of the 300 m Drake span (3-150 Hz job, mesh tolerance 1e-4) with
`spanfe modes --export-matrices`, then times
  * spanfe: the whole CLI job (parse, mesh, assemble, count, solve, read shapes, JSON),
  * scipy:  eigsh shift-invert with 16-shift spectrum slicing over the same band on those
            matrices, each slice's modes filtered to its interval, k = the slice's true
            count + 6.
Prints the median wall times and the ratios: scipy on the same matrices, and scipy on the
cubic's matrices (what a user with cubic Hermite matrices at the same accuracy runs) against
the default job. Needs numpy and scipy.
"""
import json, subprocess, sys, tempfile, time, os
import numpy as np
import scipy.io, scipy.sparse.linalg as sla

MODEL = "models/drake-300m.toml"
REPEATS = 5

def model_with_tolerance(tol):
    text = open(MODEL).read().replace("[supports]", f"[mesh]\ntolerance = {tol}\n\n[supports]")
    f = tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False)
    f.write(text); f.close()
    return f.name

def spanfe(args):
    exe = os.path.join("target", "release", "spanfe")
    return subprocess.run([exe] + args, check=True, capture_output=True, text=True).stdout

def scipy_band(K, M, f_lo, f_hi, known_hz, shifts=16):
    lo, hi = (2*np.pi*f_lo)**2, (2*np.pi*f_hi)**2
    # slices uniform in frequency, as a user would cut them
    edges = (np.linspace(np.sqrt(lo), np.sqrt(hi), shifts + 1))**2
    known = (2*np.pi*np.asarray(known_hz))**2
    found = []
    for a, b in zip(edges[:-1], edges[1:]):
        sigma = 0.5*(a + b)
        # favour scipy: k is the slice's true count (which a user would have to guess)
        # plus a small margin for the modes just outside the slice
        k = int(np.sum((known >= a) & (known < b))) + 6
        vals, vecs = sla.eigsh(K, k=k, M=M, sigma=sigma, which="LM")
        keep = (vals >= a) & (vals < b)
        found.extend(vals[keep])
    return np.sort(np.array(found))

def run(model, element):
    """(spanfe median s, scipy median s, unknowns, elements, modes agree) for one element."""
    d = tempfile.mkdtemp()
    args = ["modes", model, "--band", "3:150", "--format", "json", "--element", element]
    out = json.loads(spanfe(args + ["--export-matrices", d]))
    n_modes = len(out["modes"])
    K = scipy.io.mmread(os.path.join(d, "K.mtx")).tocsc()
    M = scipy.io.mmread(os.path.join(d, "M.mtx")).tocsc()
    t_sp = []
    for _ in range(REPEATS):
        t0 = time.perf_counter(); spanfe(args); t_sp.append(time.perf_counter()-t0)
    t_sc = []
    for _ in range(max(1, REPEATS//2)):
        t0 = time.perf_counter(); vals = scipy_band(K, M, 3.0, 150.0, [m["frequency_hz"] for m in out["modes"]]); t_sc.append(time.perf_counter()-t0)
    fs = np.sqrt(vals)/(2*np.pi)
    a, b = np.median(t_sp), np.median(t_sc)
    print(f"{element}: {K.shape[0]} unknowns, {out['mesh']['elements']} {out['mesh']['element']} elements; spanfe modes {n_modes}, scipy modes {len(fs)}")
    if len(fs) == n_modes:
        ours = np.array([m["frequency_hz"] for m in out["modes"]])
        print(f"  max relative frequency difference scipy vs spanfe: {np.max(np.abs(fs/ours-1)):.2e}")
    print(f"  spanfe (whole CLI job): {a*1e3:.1f} ms   scipy eigsh 16 shifts: {b*1e3:.1f} ms   ratio {b/a:.1f}x")
    return a, b

def main():
    tol = float(sys.argv[sys.argv.index("--tolerance")+1]) if "--tolerance" in sys.argv else 1e-4
    model = model_with_tolerance(tol)
    default, scipy_same = run(model, "auto")
    _, scipy_cubic = run(model, "cubic")
    print(f"default job {default*1e3:.1f} ms: scipy on the same matrices {scipy_same/default:.1f}x, "
          f"scipy on the cubic's matrices {scipy_cubic/default:.1f}x")

if __name__ == "__main__":
    main()
