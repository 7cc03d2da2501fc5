"""Test helper: a network given by its node chains, for contact set-ups placed by hand."""
import numpy as np

from spongemem.network import Network


def chain_network(nodes, chains, junctions=(), r=5e-5, E=1e6):
    """Rods as chains of indices into ``nodes`` (m), all of radius ``r`` (m) and Young's
    modulus ``E`` (Pa), nu = 0.3, rho = 1200 kg/m^3, elastic; ``junctions`` lists
    (node, [(rod, end), ...]) with end 0 where the rod starts at the node, 1 where it ends.
    Width and height 1 mm, layer thickness 2 r."""
    i64 = lambda a: np.array(a, np.int64)  # noqa: E731
    one = lambda v: np.full(len(chains), v)  # noqa: E731
    ptr = np.concatenate([[0], np.cumsum([len(c) for c in chains])])
    jp = np.concatenate([[0], np.cumsum([len(ends) for _, ends in junctions])])
    return Network(np.asarray(nodes, float), i64(ptr), i64([k for c in chains for k in c]),
                   one(r), one(E), one(0.3), one(1200.0), one(0.0), i64(jp),
                   i64([rod for _, ends in junctions for rod, _ in ends]),
                   i64([end for _, ends in junctions for _, end in ends]),
                   i64([node for node, _ in junctions]), 1e-3, 1e-3, 2 * r)
