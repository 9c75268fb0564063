#!/bin/sh
# The NUC benchmark with the peer tools (not run by CI). From the repository root:
#   python3 -m venv bench/.venv && bench/.venv/bin/pip install algotom==1.7.0   (once)
#   sh bench/nuc_benchmark.sh [extra options of `nuc_quality`, e.g. --quick]
# Writes bench/nuc_benchmark.csv and docs/nuc/benchmark_tables.md; the arrays go to bench/work/
# (git-ignored, about 300 MB for the full run).
set -eu
WORK=bench/work
EX="cargo run --release -p photonlab-experiments --bin nuc_quality --"
rm -rf "$WORK/peers" "$WORK/peer_times.csv"
$EX --work "$WORK" --export "$@"
bench/.venv/bin/python bench/nuc_peers.py "$WORK"
$EX --work "$WORK" "$@"
