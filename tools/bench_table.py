"""Writes the single performance table (docs/benchmarks.md) from one run of
scripts/bench.sh: criterion's median estimates, the peers' timings (numpy
plate step, scikit-image TV) measured in the same run, the targets of
docs/performance.md and the physical limit of each kernel."""

import argparse
import datetime
import json
import pathlib

# (criterion group, unit label, target, what bounds it)
KERNELS = {
    "rod_step_all_effects": (
        "node-step",
        "≤ 100 ns per node-step at n = 100 and 1000",
        "latency: a tridiagonal elimination per projection iteration, a division per row on its chain (eliminated from both ends: two chains of n/2)",
    ),
    "rod_step_self_contact": ("step", "self-contact within 1.3× of the step without it", "as above, plus the neighbour list"),
    "plate_step": (
        "step",
        "≥ 3× numpy serially, ≥ 5× on both cores",
        "10 line-FFT passes per step (the transforms alone: 1.75 ms at 256², 8.1 ms at 512², in cache)",
    ),
    "cells_step": (
        "column-step",
        "≤ 1 s per step at 512²",
        "latency: each column solve gathers four neighbours from three rows (two columns interleaved); a V-cycle moves ~450 B per fine tile below the column tops at ~10 GB/s, a quarter of what one core streams; the division stage is serial and latency-bound (~9 µs per division)",
    ),
    "tv512": (
        "process",
        "≥ 3× scikit-image as a whole process",
        "memory: six f64 arrays streamed per sweep (~8.7 ns per pixel per sweep)",
    ),
}


def sort_key(path: pathlib.Path):
    """Group, then numeric parts as numbers (64 before 128)."""
    parts = path.parent.parent.parts
    return [(0, int(p), "") if p.isdigit() else (1, 0, p) for p in parts]


def criterion_rows(root: pathlib.Path):
    for bench in sorted(root.glob("*/**/new/benchmark.json"), key=sort_key):
        meta = json.loads(bench.read_text())
        est = json.loads((bench.parent / "estimates.json").read_text())
        group = meta["group_id"]
        if group not in KERNELS:
            continue
        median_ns = est["median"]["point_estimate"]
        elems = (meta.get("throughput") or {}).get("Elements")
        yield group, meta["full_id"], median_ns, elems


def fmt_time(ns: float) -> str:
    for unit, scale in (("s", 1e9), ("ms", 1e6), ("µs", 1e3)):
        if ns >= scale:
            return f"{ns / scale:.3g} {unit}"
    return f"{ns:.3g} ns"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--criterion", type=pathlib.Path, required=True)
    ap.add_argument("--peers", type=pathlib.Path, required=True)
    ap.add_argument("--skimage", type=pathlib.Path)
    ap.add_argument("--out", type=pathlib.Path, required=True)
    a = ap.parse_args()

    numpy = {}
    f = a.peers / "numpy_plate.jsonl"
    if f.exists():
        for line in f.read_text().splitlines():
            if line.startswith("{"):
                r = json.loads(line)
                numpy[r["n"]] = r["ms_per_step_median"]
    skimage = json.loads(a.skimage.read_text()) if a.skimage and a.skimage.exists() else None

    out = [
        "# Benchmarks: one run",
        "",
        f"Written by `scripts/bench.sh` on {datetime.date.today().isoformat()} "
        "(criterion medians; the peers in the same run). Targets and history: "
        "[performance.md](performance.md). Absolute times move by ±30% between runs on "
        "these shared 2-core machines; compare within one table.",
        "",
        "| kernel | case | median | per unit | peer (same run) | target | bound by |",
        "|---|---|---|---|---|---|---|",
    ]
    shown = set()
    for group, full_id, ns, elems in criterion_rows(a.criterion):
        unit, target, bound = KERNELS[group]
        if group in shown:
            target, bound = "", ""
        shown.add(group)
        per = f"{fmt_time(ns / elems)} per {unit}" if elems and unit != "step" else ""
        peer = ""
        if group == "plate_step":
            n = next((int(p) for p in full_id.replace("/", " ").split() if p.isdigit()), None)
            # The numpy reference implements the uniform film's step only.
            if n in numpy and "lean" in full_id and "uniform" in full_id:
                peer = f"numpy {numpy[n]:.3g} ms: {numpy[n] * 1e6 / ns:.2f}×"
        if group == "tv512" and skimage and "split_bregman" in full_id:
            case = "isotropic" if "anisotropic" not in full_id else "anisotropic"
            w = skimage["cases"].get(case, {}).get("wall_median_s")
            if w:
                peer = f"scikit-image {w * 1e3:.3g} ms (solve only): {w * 1e9 / ns:.2f}×"
        out.append(f"| {group} | `{full_id}` | {fmt_time(ns)} | {per} | {peer} | {target} | {bound} |")
    log = a.peers / "logging.md"
    if log.exists():
        rows = [line for line in log.read_text().splitlines() if line.startswith("|")]
        out += ["", "Logging overhead (`--save` at each preset's cadence against no sink; target ≤ 5%):", ""] + rows
    if not numpy:
        out += ["", "numpy was not installed: no plate peer in this run."]
    if skimage is None:
        out += ["", "scikit-image was not installed: no TV peer in this run."]
    out += ["", "PyElastica is not run: no comparable scene (twist, walls, Cox drag) is set up for it."]
    a.out.write_text("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
