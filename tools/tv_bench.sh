#!/bin/sh
# scikit-image timing, then the Rust benchmark on the same input (in-process
# comparison and the time-to-accuracy table), then the whole-process
# comparison `biofilm denoise` vs python + scikit-image at tol 1e-3 and 1e-5.
# The last step needs target/release/biofilm (e.g. from
# `cargo test --release --test cli`, or `cargo build --release`).
set -e
cd "$(dirname "$0")/.."
nice -n 10 python3 tools/skimage_bench.py --repeats "${REPEATS:-9}"
nice -n 10 cargo bench --bench denoise -- "$@"
nice -n 10 python3 tools/tv_process_bench.py --repeats "${REPEATS:-7}"
