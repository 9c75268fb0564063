"""The per-family tables of docs/nuc/benchmark.md ("Results per family"), computed from
bench/nuc_benchmark.csv (written by `nuc_quality`). Standard library only.

    python3 bench/nuc_family_tables.py [bench/nuc_benchmark.csv]
"""
import collections
import csv
import sys

METHODS = [
    "MIRE",
    "ADMIRE",
    "ADMIRE adaptive step",
    "thesis adaptive step",
    "TV-line",
    "column statistics",
    "algotom-sorting",
    "algotom-wavelet-fft",
]
FAMILIES = ["offset", "gain-offset", "gamma", "bowed", "drift", "rows"]


def main(path):
    rmse = collections.defaultdict(dict)  # (family, method) -> {case: value}
    for r in csv.DictReader(open(path, newline="")):
        if r["rmse_ci"] and r["family"] in FAMILIES:
            rmse[(r["family"], r["method"])][r["case"]] = float(r["rmse_ci"])
    head = "| family (cases) | " + " | ".join(METHODS) + " |"
    rule = "|---" * (len(METHODS) + 1) + "|"
    print("Mean RMSE^CI (lower is better):\n")
    print(head)
    print(rule)
    for f in FAMILIES:
        n = len(rmse[(f, "MIRE")])
        cells = []
        for m in METHODS:
            v = list(rmse[(f, m)].values())
            cells.append(f"{sum(v) / len(v):.2f}")
        print(f"| {f} ({n}) | " + " | ".join(cells) + " |")
    print("\nWorst case, RMSE^CI relative to MIRE's on the same case:\n")
    print(head)
    print(rule)
    for f in FAMILIES:
        mire = rmse[(f, "MIRE")]
        n = len(mire)
        cells = []
        for m in METHODS:
            ratios = [v / mire[c] for c, v in rmse[(f, m)].items() if mire[c] > 0]
            cells.append(f"{max(ratios):.3f}")
        print(f"| {f} ({n}) | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "bench/nuc_benchmark.csv")
