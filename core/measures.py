"""The paper's measures (Sec. 3.2): beta, gamma, alpha and delta.

beta (information gain, Sec. 3.2.1) is prod_i P(F_i) * P(S) with
P(F_i) = |LF_i| / m and P(S) = |LS| / m, evaluated on the knowledge the answer
to q would give, with propagation: an object question's answer labels all of
the target's features (so every object sharing one of its instances gains that
label, and every object whose features all become known is labeled); a feature
question's answer labels that feature instance. Every candidate's beta has the
same denominator m^(n+1), so core compares the integer numerators
prod_i |LF_i| * |LS|: equal betas then tie exactly.

gamma (unambiguity, Sec. 3.2.2) is the chi-square density with k = 2 shifted
by one: 0.5 * exp(-(x - 1) / 2) for x >= 1 and 0 for x = 0, where x is the
number of scene objects that satisfy the query's context.

alpha (human confusion, Sec. 3.2.3) is the query's level (`Query.level`), and
delta = beta * gamma is the proposed utility (core.strategies.proposed).
"""

from __future__ import annotations

import math

import numpy as np

from curiobot.core.knowledge import KnowledgeBase


def gamma(x: np.ndarray | int) -> np.ndarray | float:
    """Unambiguity: 0.5 * exp(-(x - 1) / 2) for x >= 1, else 0 (elementwise for arrays)."""
    if isinstance(x, np.ndarray):
        xf = x.astype(float)
        return np.where(xf >= 1, 0.5 * np.exp(-(xf - 1.0) / 2.0), 0.0)
    return 0.5 * math.exp(-(x - 1) / 2) if x >= 1 else 0.0


def denominator(kb: KnowledgeBase) -> int:
    """m^(n+1): what every beta numerator is divided by."""
    return kb.m ** (kb.n + 1)


def current_beta(kb: KnowledgeBase) -> int:
    """The numerator prod_i |LF_i| * |LS| of the knowledge as it is now."""
    out = kb.ls_count()
    for c in kb.lf_counts():
        out *= c
    return out


def beta_table(kb: KnowledgeBase) -> np.ndarray:
    """Exact beta numerators of every (target index, type) pair, shape (m, n + 1).

    Column 0 is the object question, column i + 1 the question about feature
    i. Pairs that cannot be asked (a labeled object, a labeled feature) hold
    values that mean nothing; the candidate set never contains them. The dtype
    is int64, or Python ints (object) when m^(n+1) could overflow int64.
    """
    ls_after, lf_after = _after(kb)
    dtype: type = np.int64 if kb.m ** (kb.n + 1) < 2**62 else object
    out = ls_after.astype(dtype)
    for lf in lf_after:
        out = out * lf.astype(dtype)
    return out


def gain_table(kb: KnowledgeBase) -> np.ndarray:
    """How many labels (|LS| + sum_i |LF_i|) each (target, type) answer would add, (m, n + 1)."""
    ls_after, lf_after = _after(kb)
    total = ls_after - kb.ls_count()
    for lf, now in zip(lf_after, kb.lf_counts(), strict=True):
        total = total + (lf - now)
    return total


def _after(kb: KnowledgeBase) -> tuple[np.ndarray, list[np.ndarray]]:
    """|LS| and each |LF_i| after the answer to every (target, type) pair, each (m, n + 1)."""
    m, n = kb.m, kb.n
    lab = kb.labeled_mask()
    ls = kb.ls_mask()
    us = ~ls
    lf = lab.sum(axis=1).astype(np.int64)
    n_ls = int(ls.sum())
    inst = kb.instances
    sizes = kb.instance_sizes
    # lf_i if the target's i-th instance gets labeled (no change when it already is).
    grown = [np.where(lab[i], lf[i], lf[i] + sizes[i][inst[i]]) for i in range(n)]
    ls_after = np.empty((m, n + 1), dtype=np.int64)
    lf_after = [np.empty((m, n + 1), dtype=np.int64) for _ in range(n)]
    # Object question: every feature of the target becomes labeled.
    ls_after[:, 0] = n_ls + _completed_by_object(kb, us, lab)
    for i in range(n):
        lf_after[i][:, 0] = grown[i]
    # Feature question about feature i: the target's i-th instance becomes labeled,
    # which labels every US object of that instance whose other features are known.
    for i in range(n):
        others = np.ones(m, dtype=bool)
        for j in range(n):
            if j != i:
                others &= lab[j]
        completes = np.bincount(inst[i][us & others], minlength=len(sizes[i]))
        ls_after[:, i + 1] = n_ls + np.where(lab[i], 0, completes[inst[i]])
        for j in range(n):
            lf_after[j][:, i + 1] = grown[i] if j == i else lf[j]
    return ls_after, lf_after


def _completed_by_object(kb: KnowledgeBase, us: np.ndarray, lab: np.ndarray) -> np.ndarray:
    """For every target t, how many US objects become labeled when t's instances are.

    An object o in US qualifies when each of its unlabeled features has t's
    instance. Grouping US objects by (set of unlabeled features, their
    instances) makes that a lookup per subset of features.
    """
    m, n = kb.m, kb.n
    inst = kb.instances.astype(np.int64)
    radix = [int(inst[i].max()) + 1 if m else 1 for i in range(n)]
    unl = ~lab
    subset_of = np.zeros(m, dtype=np.int64)
    for i in range(n):
        subset_of |= unl[i].astype(np.int64) << i
    total = np.zeros(m, dtype=np.int64)
    for subset in range(1, 1 << n):
        chosen = [i for i in range(n) if subset >> i & 1]
        members = us & (subset_of == subset)
        if not members.any():
            continue
        key_all = np.zeros(m, dtype=np.int64)
        for i in chosen:
            key_all = key_all * radix[i] + inst[i]
        keys, counts = np.unique(key_all[members], return_counts=True)
        pos = np.searchsorted(keys, key_all)
        pos_c = np.minimum(pos, len(keys) - 1)
        hit = keys[pos_c] == key_all
        total += np.where(hit, counts[pos_c], 0)
    return total


def at_stake(kb: KnowledgeBase, feature: int, instance: int) -> int:
    """How many labels rest on one feature instance's label: the measure of a verification.

    A yes/no verification question (core.verification) teaches no new label,
    so its beta is the current beta for every such question and ranks
    nothing. What it buys is certainty about labels already counted: every
    object that has the instance carries the label as its feature label, and
    those in LS carry it in their object label too. A wrong label costs that
    many wrong labels, so that many is what confirming it is worth.
    """
    members = kb.instances[feature] == instance
    return int(members.sum() + (members & kb.ls_mask()).sum())


def verification_score(kb: KnowledgeBase, feature: int, instance: int, matches: int) -> float:
    """The labels at stake, times gamma of the question's matches: a confirmation is
    worth as much as the labels it secures, and only if the human can tell which
    object it means (x = 1 gives gamma's maximum, 0.5)."""
    return at_stake(kb, feature, instance) * float(gamma(matches))
