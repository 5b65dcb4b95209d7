"""The halfspace-induced potential of [XLZ19] Sect. IV-B (Eqs. 8-13, math.md §9).

For a set of state-action pairs, each state s_t and each alternative action a' gives a normal
vector of the halfspace omega^T (mu(s_t, a_t) - mu(s_t, a')) >= 0 (Eq. 9; with the policy's
action pi(s_t) in place of a_t for H_Dpi, Eq. 10), normalised (Eq. 11). The alternatives a' are
drawn uniformly from the action space, the same draws for a set and its policy set. Two sets of
normals are compared by greedy best-pair matching (Eq. 13's sim(n1, n2) = (1 + cos) / 2, the
most similar pair first, each vector used once, until one set is exhausted; the mean score);
the potential is dU = sim(N_HD, N_HDpi) - sim(N_HF, N_HFpi) (Eq. 12).
"""
from __future__ import annotations

import numpy as np


def normals(mu_taken: np.ndarray, mu_alternative: np.ndarray) -> np.ndarray:
    """Unit normals (n, k) from mu(s, a) (N, k) and mu(s, a') (N, M, k): one per (s, a') whose
    difference is not zero."""
    diff = (mu_taken[:, None, :] - mu_alternative).reshape(-1, mu_taken.shape[-1])
    norm = np.linalg.norm(diff, axis=1)
    keep = norm > 1e-12
    return diff[keep] / norm[keep, None]


def set_similarity(a: np.ndarray, b: np.ndarray) -> float:
    """Greedy best-pair similarity of unit-vector sets ``a`` (n, k) and ``b`` (m, k).

    Picks pairs in order of decreasing (1 + cos) / 2, each vector at most once, until one set
    is used up, and averages their scores; exactly the greedy procedure of [XLZ19] Sect. IV-B,
    computed in rounds: every pair that is the best of both its row and its column among the
    vectors left is one greedy would take (the highest pair left always is one), so a round
    takes them all at once.
    """
    if len(a) == 0 or len(b) == 0:
        raise ValueError("a, b: the similarity of empty normal sets is undefined")
    score = (1.0 + a @ b.T) / 2.0
    taken = []
    while score.size:
        best_col = np.argmax(score, axis=1)
        best_row = np.argmax(score, axis=0)
        mutual = np.flatnonzero(best_row[best_col] == np.arange(len(score)))
        taken.append(score[mutual, best_col[mutual]])
        keep_rows = np.ones(score.shape[0], bool)
        keep_cols = np.ones(score.shape[1], bool)
        keep_rows[mutual] = False
        keep_cols[best_col[mutual]] = False
        score = score[keep_rows][:, keep_cols]
    return float(np.mean(np.concatenate(taken)))


def potential(success: tuple[np.ndarray, np.ndarray, np.ndarray],
              failure: tuple[np.ndarray, np.ndarray, np.ndarray]) -> float:
    """dU (Eq. 12) from (mu(s, a_demo) (N, k), mu(s, pi(s)) (N, k), mu(s, a') (N, M, k)) of
    the successful and of the failed demonstrations' pairs."""
    def sim(taken, policy, alternative):
        return set_similarity(normals(taken, alternative), normals(policy, alternative))
    return sim(*success) - sim(*failure)
