"""Solve the hole system bench_fill wrote with scipy's best CHOLMOD-free solvers (same matrix, same
right-hand side, same repeats as bench_fill), and print each one's median time and accuracy.

The system is symmetric positive definite, so each solver is given what suits it:
  - SuperLU (`spsolve`, and `splu` + solve) with the minimum-degree ordering on A^T + A
    (`permc_spec="MMD_AT_PLUS_A"`), the right one for a symmetric pattern; the default COLAMD is
    timed too, as users get it;
  - conjugate gradients with a Jacobi preconditioner, and with an incomplete factorisation
    (`spilu`: scipy has no incomplete Cholesky, and ILU of an SPD matrix is its stand-in), each
    to a relative residual of 1e-10 (the same hole MAE as the direct solvers).
The preconditioner's and the factorisation's set-up are timed with the solve, as CHOLMOD's
analyse + factorise are. The fastest of these is the comparison (SCIPY_MS, SCIPY_BEST).

usage: fill_compare.py DIR [--repeat R]
"""
import sys
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

d = sys.argv[1]
repeat = int(sys.argv[sys.argv.index("--repeat") + 1]) if "--repeat" in sys.argv else 5
row = np.fromfile(f"{d}/row.i32", dtype=np.int32)
col = np.fromfile(f"{d}/col.i32", dtype=np.int32)
val = np.fromfile(f"{d}/val.f64")
rhs = np.fromfile(f"{d}/rhs.f64")
ours = np.fromfile(f"{d}/sol.f64")
truth = np.fromfile(f"{d}/truth.f64")
n = rhs.size
low = sp.coo_matrix((val, (row, col)), shape=(n, n)).tocsc()
A = (low + sp.tril(low, -1).T).tocsc()  # full symmetric matrix from the stored lower triangle
A_csr = A.tocsr()


def cg(precondition):
    M = precondition()
    x, info = spla.cg(A_csr, rhs, tol=1e-10, atol=0.0, maxiter=20000, M=M)
    if info != 0:
        raise RuntimeError(f"cg did not converge (info {info})")
    return x


def jacobi():
    inv = 1.0 / A_csr.diagonal()
    return spla.LinearOperator((n, n), matvec=lambda v: inv * v, dtype=np.float64)


def ilu():
    f = spla.spilu(A, drop_tol=1e-4, fill_factor=10, permc_spec="MMD_AT_PLUS_A")
    return spla.LinearOperator((n, n), matvec=f.solve, dtype=np.float64)


solvers = [
    ("spsolve (SuperLU, MMD_AT_PLUS_A)", lambda: spla.spsolve(A, rhs, permc_spec="MMD_AT_PLUS_A")),
    ("splu (MMD_AT_PLUS_A) + solve", lambda: spla.splu(A, permc_spec="MMD_AT_PLUS_A").solve(rhs)),
    ("spsolve (SuperLU, default COLAMD)", lambda: spla.spsolve(A, rhs)),
    ("cg + Jacobi (rtol 1e-10)", lambda: cg(jacobi)),
    ("cg + ILU (spilu 1e-4, rtol 1e-10)", lambda: cg(ilu)),
]
results = {}
for name, solve in solvers:
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        x = solve()
        t.append((time.perf_counter() - t0) * 1000)
    ok = truth > 0
    results[name] = (float(np.median(t)), np.abs(x - ours).max(), np.abs(x[ok] - truth[ok]).mean() * 1000)
for name, (ms, diff, mae) in results.items():
    print(f"scipy {name}: {ms:.1f} ms (median of {repeat}), max |x - cholmod| = {diff:.2e} m, hole MAE {mae:.2f} mm")
best = min(results, key=lambda k: results[k][0])
print(f"SCIPY_MS {results[best][0]:.3f}")
print(f"SCIPY_BEST {best}")
