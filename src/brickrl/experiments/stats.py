"""Statistics over seeds: medians, quartiles, bootstrap confidence intervals, bands."""

import warnings

import numpy as np


def describe(values, seed=0, resamples=2000, level=0.95):
    """Median, interquartile range and a bootstrap CI of the median; None-safe.

    Returns a dict (n, median, q1, q3, ci_low, ci_high); the figures are None when
    there are no values.
    """
    x = np.asarray([v for v in values if v is not None], dtype=float)
    if x.size == 0:
        return {"n": 0, "median": None, "q1": None, "q3": None, "ci_low": None, "ci_high": None}
    rng = np.random.default_rng(seed)
    medians = np.median(rng.choice(x, size=(resamples, x.size), replace=True), axis=1)
    tail = (1 - level) / 2 * 100
    return {"n": int(x.size), "median": float(np.median(x)), "q1": float(np.percentile(x, 25)),
            "q3": float(np.percentile(x, 75)), "ci_low": float(np.percentile(medians, tail)),
            "ci_high": float(np.percentile(medians, 100 - tail))}


def band(curves):
    """Mean and a normal-approximation 95% band across equally long curves; NaN entries
    (an episode without the figure, e.g. no arrival) are left out of each point."""
    a = np.asarray(curves, dtype=float)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a point with no value stays NaN
        mean = np.nanmean(a, axis=0)
        count = np.sum(~np.isnan(a), axis=0)
        sd = np.nanstd(a, axis=0, ddof=1) if a.shape[0] > 1 else np.zeros(a.shape[1])
    half = np.where(count > 1, 1.959964 * np.nan_to_num(sd) / np.sqrt(np.maximum(count, 1)), 0.0)
    return mean, mean - half, mean + half
