#!/usr/bin/env python3
"""Whole-process TV comparison at 512²: `biofilm denoise IN.npy OUT.npy` against a
fresh python process that imports numpy and scikit-image, loads IN.npy, runs
denoise_tv_bregman and saves the result, both timed from process start to exit.

Same input as benches/denoise.rs and tools/skimage_bench.py (a disc of 1 on 0 plus
Gaussian noise sigma = 0.2), same fidelity weight (mu = weight = 5, lambda = 10),
same stopping tolerance on the RMS change (eps = tol) and the same iteration cap,
isotropic TV. The two commands alternate, `--repeats` times per tolerance;
medians are reported, with the iterations, the RMS distance of each result to the
clean disc and between the two results.

Usage: python3 tools/tv_process_bench.py [--bin target/release/biofilm] [--repeats 7]
       [--tols 1e-3 1e-5] [--max-iter 1000] [--solver split_bregman]
"""
import argparse
import json
import pathlib
import re
import statistics
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from skimage_bench import N, WEIGHT, bench_input  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parent.parent
OUT = ROOT / "target" / "tv-bench"

SKIMAGE = """
import sys
import numpy as np
from skimage.restoration import denoise_tv_bregman
img = np.load(sys.argv[1])
out = denoise_tv_bregman(img, weight=float(sys.argv[3]), max_num_iter=int(sys.argv[5]), eps=float(sys.argv[4]),
                         isotropic=True)
np.save(sys.argv[2], out)
"""


def run(cmd):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"{cmd[0]} failed ({p.returncode}): {p.stderr}")
    return wall, p.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=str(ROOT / "target" / "release" / "biofilm"))
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--tols", type=float, nargs="+", default=[1e-3, 1e-5])
    ap.add_argument("--max-iter", type=int, default=1000)
    ap.add_argument("--solver", default="split_bregman")
    args = ap.parse_args()
    OUT.mkdir(parents=True, exist_ok=True)
    img = bench_input()
    j, i = np.mgrid[0:N, 0:N]
    clean = (((i - N // 2) ** 2 + (j - N // 2) ** 2) < (N // 4) ** 2).astype(np.float64)
    inp = OUT / "input.npy"
    np.save(inp, img)
    rms = lambda a, b: float(np.sqrt(np.mean((a - b) ** 2)))  # noqa: E731
    import skimage

    summary = dict(skimage=skimage.__version__, numpy=np.__version__, python=sys.version.split()[0], n=N,
                   weight=WEIGHT, max_iter=args.max_iter, repeats=args.repeats, solver=args.solver, cases=[])
    print(f"{'tol':>6} {'biofilm s':>10} {'iters':>6} {'python+skimage s':>17} {'ratio':>6} "
          f"{'RMS to clean (ours, skimage)':>29} {'RMS ours-skimage':>17}")
    for tol in args.tols:
        ours_out, sk_out = OUT / f"process_ours_{tol:g}.npy", OUT / f"process_skimage_{tol:g}.npy"
        ours_cmd = [args.bin, "denoise", str(inp), str(ours_out), "--mu", str(WEIGHT), "--lambda", str(2 * WEIGHT),
                    "--tol", str(tol), "--max-iter", str(args.max_iter), "--solver", args.solver, "--force"]
        sk_cmd = [sys.executable, "-c", SKIMAGE, str(inp), str(sk_out), str(WEIGHT), str(tol), str(args.max_iter)]
        t_ours, t_sk, text = [], [], ""
        for _ in range(args.repeats):
            w, text = run(ours_cmd)
            t_ours.append(w)
            t_sk.append(run(sk_cmd)[0])
        iters = int(re.search(r"(\d+) iterations", text).group(1))
        a, b = np.load(ours_out), np.load(sk_out)
        mo, ms = statistics.median(t_ours), statistics.median(t_sk)
        case = dict(tol=tol, ours_median_s=mo, skimage_median_s=ms, ratio=ms / mo, ours_iterations=iters,
                    ours_runs_s=t_ours, skimage_runs_s=t_sk, rms_to_clean_ours=rms(a, clean),
                    rms_to_clean_skimage=rms(b, clean), rms_ours_vs_skimage=rms(a, b), ours_stdout=text.strip())
        summary["cases"].append(case)
        print(f"{tol:>6g} {mo:>10.3f} {iters:>6} {ms:>17.3f} {ms / mo:>5.2f}x "
              f"{case['rms_to_clean_ours']:>14.2e} {case['rms_to_clean_skimage']:>14.2e} "
              f"{case['rms_ours_vs_skimage']:>17.2e}")
    (OUT / "process.json").write_text(json.dumps(summary, indent=1) + "\n")


if __name__ == "__main__":
    main()
