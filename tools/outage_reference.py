#!/usr/bin/env python3
"""Independent check of Umbra's outage probability for one Rician link, against SciPy.

    python tools/outage_reference.py VALUES.json

VALUES.json lists {"k": K, "q": q, "p": p}: Umbra's P(y' < q) for a Rician power gain y' of
factor K and unit mean. y' is sigma^2 times a non-central chi-square of 2 degrees of freedom and
non-centrality 2K, with 2 sigma^2 = 1/(K+1), so P(y' < q) = ncx2.cdf(2(K+1)q, 2, 2K) (the Marcum-Q
closed form 1 - Q1(sqrt(2K), sqrt(2(K+1)q))). Exit status 0 when every value agrees to 1e-9, 1
otherwise, with one line per disagreement.
"""
import json
import sys

from scipy.stats import chi2, ncx2


def reference(k, q):
    x = 2.0 * (k + 1.0) * q
    return chi2.cdf(x, 2) if k == 0 else ncx2.cdf(x, 2, 2.0 * k)


def main(path):
    values = json.load(open(path))
    worst = 0.0
    bad = []
    for v in values:
        want = reference(v["k"], v["q"])
        err = abs(v["p"] - want)
        worst = max(worst, err)
        if not err <= 1e-9:
            bad.append(f"K = {v['k']}, q = {v['q']}: umbra {v['p']!r}, scipy {want!r} (|diff| {err:.3e})")
    for line in bad:
        print(line)
    print(f"{len(values)} values, {len(bad)} beyond 1e-9, largest |diff| {worst:.3e}", file=sys.stderr)
    return 1 if bad or not values else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
