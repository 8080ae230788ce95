#!/usr/bin/env python3
"""The max-margin bench's peer: libsvm (scikit-learn's SVC with a linear kernel) on the same
comparisons the Rust bench solves, timed on this machine in the same run.

The bench (`cargo bench --features bench -- irl/`) writes its comparisons to
target/irl_bench_diffs.csv and runs this script after its own measurement. The script makes its
own virtual environment (under ~/.cache, once) with a pinned scikit-learn and re-runs itself
there. The max-margin problem through the origin, max t s.t. w·d_k ≥ t, ‖w‖ ≤ 1, is the hard-
margin SVM on the points d_k (label +1) and -d_k (label -1): the data are symmetric, so the
intercept is 0 and w/‖w‖ is the same direction. A large C makes the soft SVM hard.
Prints one JSON line: the fit's best and median time over the repeats, and the margin found.
"""
import json
import os
import subprocess
import sys
import time
import venv

SKLEARN = "scikit-learn==1.5.2"
VENV = os.path.expanduser("~/.cache/habitbot-bench-venv")


def ensure_venv():
    python = os.path.join(VENV, "bin", "python")
    if os.path.realpath(sys.prefix) != os.path.realpath(VENV):
        if not os.path.exists(python):
            venv.create(VENV, with_pip=True)
        os.execv(python, [python, *sys.argv])
    try:
        import sklearn  # noqa: F401
    except ImportError:
        subprocess.run([python, "-m", "pip", "install", "--quiet", SKLEARN], check=True)


def main():
    ensure_venv()
    import numpy as np
    from sklearn.svm import SVC

    path = sys.argv[1] if len(sys.argv) > 1 else "target/irl_bench_diffs.csv"
    diffs = np.loadtxt(path, delimiter=",")
    x = np.vstack([diffs, -diffs])
    y = np.concatenate([np.ones(len(diffs)), -np.ones(len(diffs))])
    result = {"peer": f"libsvm via {SKLEARN}, SVC(kernel='linear', C=1e6)", "comparisons": len(diffs),
              "dimensions": diffs.shape[1]}
    # libsvm's default stopping tolerance, and one as strict as the cone solver's answer (its
    # margin then agrees with clarabel's to 6 digits; at the default, to about 3).
    for name, tol in [("default_tol", 1e-3), ("tol_1e-6", 1e-6)]:
        times = []
        for _ in range(int(os.environ.get("REPEATS", "10"))):
            svc = SVC(kernel="linear", C=1e6, tol=tol)
            start = time.perf_counter()
            svc.fit(x, y)
            times.append(time.perf_counter() - start)
        w = svc.coef_[0]
        times.sort()
        result[name] = {"best_ms": times[0] * 1e3, "median_ms": times[len(times) // 2] * 1e3,
                        "margin": float(np.min(diffs @ w) / np.linalg.norm(w))}
    print(json.dumps(result))


if __name__ == "__main__":
    main()
