"""Newmark (average acceleration) stepping in scipy on spanfe's own matrices.

    python3 benches/newmark_scipy.py

Exports K and M of benches/newmark-4000.toml with `spanfe modes --export-matrices`, forms
C = 0.1 M + 1e-5 K, factors K_eff = K + M/(β dt²) + γ C/(β dt) once with `splu`, and times
the steps (two sparse products and one triangular solve pair each), as a user would write
them. Prints the time per step; `cargo bench --bench dynamics` measures spanfe's step on
the same model. Needs numpy and scipy.
"""
import os, subprocess, tempfile, time
import numpy as np
import scipy.io
from scipy.sparse.linalg import splu

def main():
    d = tempfile.mkdtemp()
    exe = os.path.join("target", "release", "spanfe")
    subprocess.run([exe, "modes", "benches/newmark-4000.toml", "--count", "1", "--export-matrices", d],
                   check=True, capture_output=True)
    K = scipy.io.mmread(os.path.join(d, "K.mtx")).tocsc()
    M = scipy.io.mmread(os.path.join(d, "M.mtx")).tocsc()
    C = (0.1 * M + 1e-5 * K).tocsc()
    n = K.shape[0]
    dt, beta, gamma = 1.0 / (20 * 150.0), 0.25, 0.5
    a0, a1, a2 = 1 / (beta * dt * dt), gamma / (beta * dt), 1 / (beta * dt)
    a3, a4, a5 = 1 / (2 * beta) - 1, gamma / beta - 1, dt / 2 * (gamma / beta - 2)
    lu = splu((K + a0 * M + a1 * C).tocsc())
    f = np.zeros(n); f[n // 2] = 1.0
    u = np.zeros(n); v = np.zeros(n); a = np.zeros(n)
    steps = 3000
    t0 = time.perf_counter()
    for k in range(steps):
        rhs = f * np.sin(2 * np.pi * 32.0 * k * dt) + M @ (a0 * u + a2 * v + a3 * a) + C @ (a1 * u + a4 * v + a5 * a)
        un = lu.solve(rhs)
        an = a0 * (un - u) - a2 * v - a3 * a
        v = v + dt * ((1 - gamma) * a + gamma * an)
        u, a = un, an
    t = (time.perf_counter() - t0) / steps
    print(f"scipy splu Newmark: {n} unknowns, {t * 1e6:.1f} us per step")

if __name__ == "__main__":
    main()
