#!/usr/bin/env python3
"""An independent re-fit of tau_2 from a committed report, as a reader would make it.

Reads reports/<study>/figures/series_<cell>.csv (the cycle-mean phi_c(t) and its standard
error) and data/fits_<cell>.json (where the maximum is, tau_1 and the reported tau_2), fits
phi_c(t) = A exp(-(t - t_max) / tau_2) + c with a free asymptote c by scipy's
curve_fit (Levenberg-Marquardt, weighted by the standard errors) to the samples from
t_max + 3 tau_1 on, and compares with the reported tau_2: they must agree within 8 % or
two of the reported errors at every state point whose tau_2 is fitted. Nothing of granflow
is used but the two files. Exit status 0 when all agree, 1 otherwise, 77 without SciPy.

usage: refit_tau2.py REPORT_DIR [CELL]
"""
import csv
import json
import math
import sys

try:
    import numpy as np
    from scipy.optimize import curve_fit
except ImportError:  # the Debian packages python3-numpy and python3-scipy
    print("refit_tau2.py: numpy/scipy not installed; skipped")
    sys.exit(77)


def series(path):
    by_point = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            by_point.setdefault(int(row["state_point"]), []).append(
                (float(row["time"]), float(row["phi_c"]), float(row["phi_c_sem"])))
    return by_point


def refit(samples, t_max, start, tau_guess):
    t = np.array([s[0] for s in samples if s[0] >= start])
    y = np.array([s[1] for s in samples if s[0] >= start])
    e = np.array([s[2] for s in samples if s[0] >= start])

    def model(x, a, tau, c):
        return a * np.exp(-(x - t_max) / tau) + c

    p0 = (y[0] - y[-1], tau_guess, y[-1])
    p, cov = curve_fit(model, t, y, p0=p0, sigma=e, absolute_sigma=False, maxfev=20000)
    return p[1], math.sqrt(cov[1][1]), len(t)


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    report = sys.argv[1]
    cell = sys.argv[2] if len(sys.argv) > 2 else "H1"
    fits = json.load(open(f"{report}/data/fits_{cell}.json"))
    data = series(f"{report}/figures/series_{cell}.csv")
    bad = 0
    checked = 0
    print(f"{'state point':<16} {'reported tau_2':>20} {'re-fit tau_2':>20} {'diff %':>7} "
          f"{'diff/err':>8}")
    for k, sp in enumerate(fits["state_points"]):
        tau2 = sp["tau2"]
        if not tau2["quality"]["usable"] or not sp["tau1"]["quality"]["usable"]:
            print(f"{sp['label']:<16} {'not fitted':>20}")
            continue
        # The samples: from the sample at the maximum plus 3 tau_1 (the reported maximum time
        # is the parabola vertex; the tail is counted from the largest sample, as documented).
        samples = data[k]
        peak = max(range(len(samples)), key=lambda i: samples[i][1])
        start = samples[peak][0] + 3.0 * sp["tau1"]["tau"]["value"]
        value, err, n = refit(samples, sp["maximum"]["time"], start, tau2["tau"]["value"])
        reported, reported_err = tau2["tau"]["value"], tau2["tau"]["error"]
        diff = value - reported
        ok = abs(diff) <= 0.08 * reported or abs(diff) <= 2.0 * reported_err
        bad += not ok
        checked += 1
        print(f"{sp['label']:<16} {reported:>11.4g} ± {reported_err:<6.2g} "
              f"{value:>11.4g} ± {err:<6.2g} {100 * diff / reported:>7.2f} "
              f"{diff / reported_err:>8.2f} {'ok' if ok else 'DIFFERS'} ({n} samples)")
    print(f"{checked} state points re-fitted, {bad} differ")
    return 1 if bad or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
