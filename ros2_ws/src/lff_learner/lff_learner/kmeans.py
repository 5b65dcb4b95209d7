"""Weighted K-means, the seeding step of the weighted EM ([GB12] Sect. 2.1).

Points are assigned to the nearest centre and each centre moves to the weighted mean of its
points, until no assignment changes. A centre left without points is re-initialised at a random
data point drawn by weight ([GB12]). The first centres are drawn by weighted k-means++ (a random
initialisation that spreads the centres out, so fewer restarts are wasted).
"""
from __future__ import annotations

import numpy as np

MAX_ITER = 300


def weighted_kmeans(X: np.ndarray, sample_weight: np.ndarray, n_clusters: int,
                    rng: np.random.Generator, max_iter: int = MAX_ITER) -> np.ndarray:
    """Cluster labels of weighted K-means.

    Parameters
    ----------
    X : (N, d) points (already validated: finite)
    sample_weight : (N,) non-negative weights, not all zero
    n_clusters : K, at most the number of points with positive weight
    rng : generator for the seeding and the re-initialisation of empty clusters
    max_iter : cap on assignment rounds (an empty-cluster re-seed can keep labels moving)

    Returns
    -------
    labels : (N,) int in [0, K); every cluster holds at least one point of positive weight
    """
    p = sample_weight / sample_weight.sum()
    centres = _kmeans_plusplus(X, p, n_clusters, rng)
    labels = np.full(len(X), -1)
    for _ in range(max_iter):
        new_labels = _nearest(X, centres)
        cluster_weight = np.bincount(new_labels, sample_weight, minlength=n_clusters)
        empty = cluster_weight <= 0
        if empty.any():
            centres[empty] = X[rng.choice(len(X), size=int(empty.sum()), p=p)]
            continue
        if np.array_equal(new_labels, labels):
            break
        labels = new_labels
        weighted = X * sample_weight[:, None]
        sums = np.stack([np.bincount(labels, weighted[:, j], minlength=n_clusters)
                         for j in range(X.shape[1])], axis=1)
        centres = sums / cluster_weight[:, None]
    return _fill_empty(_nearest(X, centres), sample_weight, n_clusters)


def _kmeans_plusplus(X: np.ndarray, p: np.ndarray, n_clusters: int,
                     rng: np.random.Generator) -> np.ndarray:
    centres = np.empty((n_clusters, X.shape[1]))
    centres[0] = X[rng.choice(len(X), p=p)]
    d2 = ((X - centres[0]) ** 2).sum(1)
    for k in range(1, n_clusters):
        score = p * d2
        total = score.sum()
        # All weighted points already coincide with a centre: any weighted draw is as good.
        centres[k] = X[rng.choice(len(X), p=score / total if total > 0 else p)]
        d2 = np.minimum(d2, ((X - centres[k]) ** 2).sum(1))
    return centres


def _nearest(X: np.ndarray, centres: np.ndarray) -> np.ndarray:
    d2 = (centres ** 2).sum(1)[None, :] - 2.0 * X @ centres.T
    return np.argmin(d2, axis=1)


def _fill_empty(labels: np.ndarray, sample_weight: np.ndarray, n_clusters: int) -> np.ndarray:
    """Labels where a cluster still empty at the iteration cap takes one point of positive weight
    from the most populated cluster, so every mixture component starts from data."""
    positive = sample_weight > 0
    for k in range(n_clusters):
        if np.any(positive & (labels == k)):
            continue
        donor = int(np.argmax(np.bincount(labels[positive], minlength=n_clusters)))
        labels[np.flatnonzero(positive & (labels == donor))[0]] = k
    return labels
