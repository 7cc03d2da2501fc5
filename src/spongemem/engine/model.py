"""Mechanical model arrays derived from a :class:`~spongemem.network.Network`.

Discretisation (all SI):
- each segment of rest length h is a stretching spring EA/h;
- each interior node of a rod is a hinge of stiffness EI/hbar (hbar the mean of its two
  segments) on the deviation of the turning angle from its rest value: the discrete elastica,
  energy EI/(2 hbar) (dtheta)^2, exact for any rotation;
- at a welded junction every pair of rods meeting there gets a hinge holding their rest angle,
  with the stiffness that welds each rod end to a rigid junction core through its own half
  segment (2 EI / h), reduced to pairs by the star-delta transform;
- Kelvin-Voigt: each spring has a dashpot tau times its stiffness;
- masses are lumped, half of each segment's rho A h on each of its nodes.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from spongemem.network import Network


@dataclass
class Model:
    seg: np.ndarray
    seg_rod: np.ndarray
    seg_l0: np.ndarray
    seg_k: np.ndarray
    seg_c: np.ndarray
    seg_r: np.ndarray
    seg_E: np.ndarray
    seg_m: np.ndarray
    seg_next: np.ndarray
    owner: np.ndarray        # for each node, the one segment whose contacts test it
    deg: np.ndarray          # for each node, the number of segments sharing it (float)
    hinge: np.ndarray
    h_th0: np.ndarray        # (H, 2) cos and sin of the rest turning angle
    h_k: np.ndarray
    h_c: np.ndarray
    h_junction: np.ndarray   # True for hinges that weld two rods at a junction
    mass: np.ndarray         # physical lumped mass per node, kg
    node_r: np.ndarray
    node_E: np.ndarray

    @property
    def n_nodes(self):
        return self.mass.shape[0]


def _turning(p0, p1, p2):
    e1, e2 = p1 - p0, p2 - p1
    return math.atan2(e1[0] * e2[1] - e1[1] * e2[0], e1 @ e2)


def build_model(net: Network) -> Model:
    """Assemble springs, hinges and masses of ``net``."""
    x = net.nodes
    seg = net.segments()
    seg_rod = net.segment_rod()
    S = len(seg)
    r = net.rod_radius[seg_rod]
    E = net.rod_E[seg_rod]
    A = math.pi * r * r
    I = math.pi * r**4 / 4.0
    tau = net.rod_tau[seg_rod]
    l0 = np.linalg.norm(x[seg[:, 1]] - x[seg[:, 0]], axis=1)
    k = E * A / l0
    m_seg = net.rod_rho[seg_rod] * A * l0
    seg_next = -np.ones(S, np.int64)
    same = seg_rod[1:] == seg_rod[:-1]
    seg_next[:-1][same] = np.arange(1, S)[same]
    # interior hinges
    hinges, th0, kb, cb, hj = [], [], [], [], []
    for q in range(S - 1):
        if seg_next[q] < 0:
            continue
        a, b, c = seg[q, 0], seg[q, 1], seg[q + 1, 1]
        hbar = 0.5 * (l0[q] + l0[q + 1])
        hinges.append((a, b, c))
        th0.append(_turning(x[a], x[b], x[c]))
        kb.append(E[q] * I[q] / hbar)
        cb.append(tau[q] * E[q] * I[q] / hbar)
        hj.append(False)
    # junction hinges: every pair of rod ends at a junction
    first = np.concatenate([[0], np.cumsum(np.diff(net.rod_ptr) - 1)[:-1]])
    for jq in range(net.n_junctions):
        J = net.junction_node[jq]
        ends = []
        for slot in range(net.junction_ptr[jq], net.junction_ptr[jq + 1]):
            rod, end = net.junction_rods[slot], net.junction_ends[slot]
            nseg = net.rod_ptr[rod + 1] - net.rod_ptr[rod] - 1
            sidx = first[rod] if end == 0 else first[rod] + nseg - 1
            nb = seg[sidx, 1] if end == 0 else seg[sidx, 0]
            ends.append((nb, sidx))
        # Each rod end is welded to the junction by the bending stiffness of its own half
        # segment, k_e = 2 EI / h, about a common (rigid) junction core. Eliminating the core
        # rotation (star-delta transform) gives the pairwise springs k_e,a k_e,b / sum(k_e):
        # for two rods this is exactly an interior hinge, EI / hbar.
        ke = [2.0 * E[sidx] * I[sidx] / l0[sidx] for _, sidx in ends]
        tsum = sum(ke)
        for p in range(len(ends)):
            for q in range(p + 1, len(ends)):
                (a, sa), (c, sc) = ends[p], ends[q]
                kp = ke[p] * ke[q] / tsum
                hinges.append((a, J, c))
                th0.append(_turning(x[a], x[J], x[c]))
                kb.append(kp)
                cb.append(0.5 * (tau[sa] + tau[sc]) * kp)
                hj.append(True)
    N = net.n_nodes
    mass = np.zeros(N)
    np.add.at(mass, seg[:, 0], 0.5 * m_seg)
    np.add.at(mass, seg[:, 1], 0.5 * m_seg)
    node_r = np.zeros(N)
    node_E = np.zeros(N)
    for col in range(2):
        np.maximum.at(node_r, seg[:, col], r)
        np.maximum.at(node_E, seg[:, col], E)
    H = len(hinges)
    # hinges in the order of their middle node: the force passes give each thread a contiguous
    # range of hinges, and the junction hinges (listed after the rods' own) then lie with the
    # nodes and rods of the same thread
    order = np.argsort(np.array([h[1] for h in hinges], np.int64), kind="stable")
    hinges = [hinges[i] for i in order]
    th0, kb, cb, hj = (np.asarray(a)[order] if H else np.asarray(a) for a in (th0, kb, cb, hj))
    owner = np.full(N, -1, np.int64)
    owner[seg[::-1, 1]] = np.arange(S)[::-1]
    owner[seg[::-1, 0]] = np.arange(S)[::-1]
    deg = np.bincount(seg.ravel(), minlength=N).astype(float)
    return Model(seg, seg_rod, l0, k, tau * k, r, E, m_seg, seg_next, owner, deg,
                 np.array(hinges, np.int64).reshape(H, 3),
                 np.stack([np.cos(th0), np.sin(th0)], 1).reshape(H, 2), np.array(kb),
                 np.array(cb), np.array(hj, bool), mass, node_r, node_E)


def stable_dt(model: Model, mass: np.ndarray, kn_factor: float, zeta: float,
              safety: float = 0.5, contacts_per_node: int = 2, viscous: bool = True) -> float:
    """Stable explicit time step in s.

    The highest angular frequency is bounded with Gershgorin's theorem, omega_max^2 <=
    max_i sum_j |K_ij| / m_i, from stretching (2 EA/h per segment), bending (hinge stiffness
    times the node's angle gradients) and ``contacts_per_node`` contacts of stiffness
    2 kn each; viscous terms (Kelvin-Voigt tau, contact damping ratio zeta) shorten the
    critical step 2/omega to 2/omega (sqrt(1 + z^2) - z). ``safety`` (default 0.5) multiplies
    the result. ``viscous=False`` leaves Kelvin-Voigt out (the step of a relaxation, which
    runs without it).
    """
    N = mass.shape[0]
    row = np.zeros(N)
    np.add.at(row, model.seg[:, 0], 2 * model.seg_k)
    np.add.at(row, model.seg[:, 1], 2 * model.seg_k)
    if len(model.hinge):
        h = model.hinge
        g1 = 1.0 / model.seg_l0.min()
        # |d theta / dx| is at most 1/h at the ends and 2/h at the centre; sum of all is 4/h
        for col, g in ((0, g1), (1, 2 * g1), (2, g1)):
            np.add.at(row, h[:, col], model.h_k * g * 4 * g1)
    kn = 2.0 * kn_factor * model.node_E
    row += contacts_per_node * 2 * kn
    omega = math.sqrt(float(np.max(row / mass)))
    tau = max(float(np.max(model.seg_c / model.seg_k)) if len(model.seg_k) and viscous else 0.0,
              0.0)
    z = max(0.5 * tau * omega, zeta)
    return safety * 2.0 / omega * (math.sqrt(1 + z * z) - z)
