"""The embedded default run of ``spongemem demo``: the paper's experiment in one command.

On a 2D honeycomb: compress to an elastic strain and run P2; release; compress to a plastic
strain and run P2; from the pristine network, quasi-statically, compress to the plastic strain,
indent, withdraw, release, re-compress and indent again (the erase check); P1 at the plastic
strain to 1 and 3 rod lengths (with the first plastic P2 cycle, the paper's loops of fig.
2c-d); then from the
pristine network the same plastic P2 with rod-rod mu = 0 (friction is the cause; the plates,
floor and punch keep mu = 0.5, since with frictionless plates the whole sample slides and
re-buckles under the punch, which is a different experiment).
"""
from __future__ import annotations

from spongemem.protocol.config import RunConfig, parse_config

L = 5e-4      # rod length, m
R = 8e-5      # rod radius, m (r/l = 0.16: struts thick enough to touch once buckled)
ELASTIC, PLASTIC = 0.1, 0.6


def demo_dict(quick: bool = False, seed: int = 1) -> dict:
    """The demo config as a plain dict (SI units); ``seed`` is the network seed."""
    nx, ny = (6, 4) if quick else (10, 5)
    p2 = {"type": "p2", "I_c": [2 * L, 2.5 * L, 3 * L]}
    p2_short = {"type": "p2", "I_c": [2 * L, 3 * L]}
    indent = {"type": "indent", "depth": 2 * L}
    # the paper's fig. 2c-d protocol, every indentation into the erased, re-compressed
    # sample; with the first plastic P2 cycle (the same protocol, to 2 l) the loops of claim 6
    p1 = {"type": "p1", "gamma": PLASTIC, "I_c": [1 * L, 3 * L]}
    qs, rate = ({"type": "solver", "mode": m} for m in ("quasistatic", "rate"))
    return {
        "name": "demo-quick" if quick else "demo",
        "network": {"kind": "honeycomb", "nx": nx, "ny": ny, "l": L, "r": R, "segments": 4,
                    "perturbation": 0.05, "seed": seed},
        "contact": {"mu": 0.5},
        "indenters": [{"name": "indenter", "shape": "flat", "width": 4 * L}],
        "solver": {"mode": "rate", "inertial_number": 0.05, "max_iter": 10_000,
                   "plate_increment": R},
        "output": {"samples_per_rod": 8, "snapshots": True},
        "steps": [
            {"type": "compress", "gamma": ELASTIC}, p2_short, {"type": "release"},
            {"type": "compress", "gamma": PLASTIC}, p2,
            # the erase check, quasi-static (see ERASE_NOTE): compress, indent, withdraw,
            # release (at the rate: it only has to come back), re-compress, indent again
            {"type": "reset"}, qs, {"type": "compress", "gamma": PLASTIC}, indent,
            {"type": "withdraw"}, rate, {"type": "release"}, qs,
            {"type": "compress", "gamma": PLASTIC}, indent, {"type": "withdraw"}, rate,
            # dissipation against depth (claim 6), at the rate, after the erase check so that
            # its rate re-compressions are not the erase check's
            {"type": "reset"}, p1,
            # the control: rod-rod friction off, plates, floor and punch unchanged
            {"type": "reset"}, {"type": "friction", "mu": 0.0, "bodies": False},
            {"type": "compress", "gamma": PLASTIC}, p2_short,
        ],
    }


def demo_config(quick: bool = False, seed: int = 1) -> RunConfig:
    """The validated demo config."""
    return parse_config(demo_dict(quick, seed))


GEOMETRY_NOTE = """\
### Why this geometry

The demo uses a 10 x 5 honeycomb with one rod family vertical (`orientation = "y"`),
l = 0.5 mm, r/l = 0.16, 4 segments per rod, a 2 mm (4 l) flat punch. It was chosen from
single-seed probes of I_d(surface)/I_c at gamma = 0.6 (P2 to 1, 2, 3 l or 2, 3 l), rod-rod
mu = 0.5 vs 0 (plates, floor and indenter mu = 0.5). They were measured with the earlier
rod-rod contact rule, which took only the closest segment of a rod: its force flipped
direction in the crook of a bend, FIRE chattered there, and the frictionless controls kept
spurious dents. Since the fix (every segment with an interior closest point, and convex
corners once) the demo's frictionless control springs back (claim 3 holds on it); the table
is kept as the record of the choice:

| network | indenter | mu = 0.5 | mu = 0 |
|---|---|---|---|
| honeycomb y, r/l = 0.16, 10 x 5 | flat 4 l | 0.04, 0.37, 0.34 | 0.16, 0.11 |
| honeycomb y, r/l = 0.16, 6 x 4 | flat 3 l | 0.34, 0.37 | 0.30, 0.27 |
| honeycomb y, r/l = 0.16, 10 x 4 | flat 2 l | 0.17, 0.09 | 0.03, 0.02 |
| honeycomb y, r/l = 0.16, 10 x 5 | flat 2 l | 0.06, 0.17 | 0.30, 0.33 |
| honeycomb x, r/l = 0.10, 10 x 4 | round 3 l | 0.11, 0.07, 0.07 | 0.03, 0.01, 0.00 |
| honeycomb x, r/l = 0.16, 10 x 4 | round 3 l | 0.07, 0.04, 0.03 | 0.01, 0.01, 0.03 |
| Voronoi, r/l = 0.12, 10 x 6 | round 3 l | 0.02, 0.01, 0.06 | - |

Only the vertical-family honeycomb with thick struts kept dents of more than 0.1 I_c. At
gamma = 0.6 its struts are packed (rod area fraction 0.7-0.9 over the height) and buckled;
which stable configuration a cycle ends in changes with perturbations as small as the
recording interval, so single runs scatter by about 0.1 I_c: compare states over seeds
(`spongemem sweep ... --seeds N`)."""


MOTION_NOTE = """\
### How the bodies move, and what it changes

The demo's cycles run at a constant rate, inertial number I_n = 0.05: plates and punch move
at I_n l / T_b, mass-proportional damping 1/T_b takes out the ringing, and a relaxation ends
every move. Its erase check runs quasi-statically (plate jumps of r, depth jumps of l/8, each
relaxed to equilibrium), switched by `solver` steps. `python -m spongemem.studies.motion` runs
the same steps both ways on the demo network (table below). What it and the runs behind this
change showed:

- **At a constant rate the compression carries drag.** Initial modulus 4.6e4 Pa against
  2.7e4 Pa quasi-statically, gamma_c 0.079 against 0.164, and a plateau only 4.6x flatter
  than the initial slope (claim 8 fails there; 8.4x quasi-statically). So the summary's
  compression observables and claim 8 come from a quasi-static compression when the run has
  one as deep as its deepest rate one (here the erase check's).
- **Rate-mode re-compression is chaotic.** After a release the network is back within
  4e-4 to 3e-3 l of the pristine one. Re-compressed at I_n = 0.05 its surface ends 0.10-0.11 l
  (RMS) from the first compression's, and the fluctuations of the fresh loading curve
  correlate with the first by 0.27 (rate) and 0.99 (rate compression, quasi-static
  indentation; motion study). Quasi-statically the numbers are 0.080 l and 0.99 (demo, one
  cycle before the release) or 0.081 l and 0.99 (study, three P2 cycles). Lower rates
  converge slowly. These single-seed figures were measured before the concave-joint contact
  fix, as the surface RMS between two compressions to 0.6: I_n = 0.1: 0.09 l; 0.05: 0.20 l;
  0.02: 0.06 l; 0.01: 0.03 l; quasi-static: 0.013 l.
- **In 2D the grip needs a rate compression, and not every one gives it.** The flat punch's
  return force went negative only on samples compressed at I_n = 0.05: -0.36, -0.12 and 0 mN
  in the demo over seeds 1-3 and -0.45 mN in the motion study. Indented quasi-statically,
  the motion study's rate-compressed sample gave 0 here (-2.4 mN in an earlier realization).
  After a quasi-static compression the return force was exactly 0 in every run: in the
  motion study, and in earlier realizations with the punch at I_n = 0.05, 0.02 or
  quasi-static (F_max 3.2, 2.7 and 3.7 mN, loop areas 494, 355 and 535 nJ, against 7.0 mN
  and 2.3 uJ in the demo's first plastic cycle now). So the grip, and most of the stiffness
  of the plastic loops, belong to the packing that a rate compression leaves. Presumably the
  drag of the moving sample compacts it from the plates inward; this was not tested. A
  quasi-static 2D sample shows no grip, which leaves it to the 3D networks, as the issue
  foresaw. Round indenters on rate-compressed samples (grip study, 10 x 4 network,
  gamma = 0.6) grip at R = 0.75 mm (-0.015 mN with indenter mu = 0.5, -0.45 mN with mu = 2),
  not at R = 0.375 mm nor when withdrawn at I_n = 0.01; in an earlier realization the same
  grid showed no grip at all, so these too are single realizations near the threshold. At
  gamma = 0.8 the rate compression still stops on the pass-through guard.
- **Dents and friction.** Quasi-statically I_d/I_c = 0.090, 0.107, 0.152 (P2 to 2, 2.5 and
  3 l), and 0.005, 0.039 with rod-rod mu = 0. At the rate: 0.167, 0.160, 0.176, and -0.10,
  -0.06. The quasi-static first cycle sits just below the 0.1 threshold, and single runs of
  this buckled packing scatter by about 0.1 I_c (`spongemem sweep ... --seeds N` for
  statistics): the demo's own first plastic cycle, on the network that the elastic section
  left, keeps only 0.073 I_c.
- **Dissipation (claim 6) is fitted on indentations into the erased sample**, as the paper's
  fig. 2c-d (P1): the demo's P1 to 1 and 3 l and its first plastic P2 cycle (2 l, the same
  protocol). A later P2 cycle starts from the previous dent and dissipates less, so P2 loops
  alone give 1.35-1.46 at the rate over their factor 1.5 in I_c. The dissipation study (table below,
  P1 to 1, 1.5, 2 and 3 l over seeds 1-3) separates the motions: at the rate alpha = 2.07, 1.96, 1.95 (the paper's quadratic
  growth, on every seed), quasi-statically 4.12, 3.74, 4.52. Quasi-static loops to 1 l are
  nearly closed (25-77 nJ against 370-710 nJ at the rate, I_d/I_c <= 0.05): the
  quasi-static packing answers a shallow punch elastically and yields from about 2 l, so
  over 1-3 l its exponent measures the onset of yield. The paper's 1-18 mm are 2-36 rod
  lengths, far beyond such an onset; whether the quasi-static exponent falls towards 2 at
  depths of many l was not tested (the demo's sample is 7.5 l high).
- **Return-point memory (claim 9) is quasi-static.** Over network seeds 1-3 (return-point
  study table) the reload of P2 cycle n meets the pristine envelope at I_c^(n-1) within 1-8 %
  and stays below it before on all three seeds quasi-statically, and on one of three at
  I_n = 0.05 (join errors 5, 24, 16 %; the other two reloads rise above dips of the envelope
  or miss it). Over the three realizations of this study so far (the engine's rounding
  changed twice) that is nine of nine quasi-statically and two of nine at the rate. The
  envelope is steep there (20-30 mN/mm) and fluctuates by about 30 % from rod to rod, so a
  shift of the reload by l/5 in depth is 20 % in force; presumably a punch moving at a
  constant rate leaves the packing shifted by that much (not examined further). The demo
  keeps the punch at I_n = 0.05 (claims 2-4 hold there in the motion study; a quasi-static
  plastic P2 costs about 50 s more and loses claims 2-4), so its claim 9 row is a rate
  result. Quasi-statically the surface after the deepest cycle can also end above the
  reference (I_d/I_c = -0.49 on seed 3), as if the punch unlocked a packing that then expands
  upward; not examined further.

### Over network seeds

The demo config with network seed 1 (the default), 2 and 3, one run each
(`spongemem demo --seed N`):

| claim | seed 1 | seed 2 | seed 3 |
|---|---|---|---|
| 1 elastic I_d/I_c | 0.000, 0.003 | -0.000, 0.003 | 0.001, 0.004 |
| 2 plastic I_d/I_c | 0.073, 0.13, 0.22 | 0.25, 0.38, 0.33 | 0.27, 0.22, 0.17 |
| 3 mu = 0 I_d/I_c | -0.10, -0.06 | 0.26, 0.15 | 0.17, 0.15 |
| 4 min F_ind (mN) | -0.36 | -0.12 | 0 |
| 5 surface RMS, dent left, correlation | 0.080 l, 4 %, 0.99 | 0.018 l, 2 %, 0.99 | 0.008 l, 4 %, 1.00 |
| 6 alpha (P1 loops, 1-3 l) | 2.05 +- 0.28 | 2.06 +- 0.27 | 1.89 +- 0.02 |
| 8 plateau slope ratio | 8.4 | 76 | 10.9 |
| 9 join error | 43 % | 34 % | 18 % |

Claims 1, 5, 6 and 8 hold on all three seeds, claims 2 and 4 on two. Claim 3 holds on seed 1
only: on seeds 2 and 3 the frictionless packing keeps dents of 0.15-0.26 I_c, as large as
the frictional ones. In this 2D model, then, a dent in the buckled packing at gamma = 0.6 is
held by its elastic multistability as well as by friction. Claim 9 fails on all three at the
rate (see above); claim 7 on all three (below).

**Rounding.** Since session 6 networks of 400 nodes or more step in two work chunks on two
threads (`Simulation.NODES_PER_CHUNK` = 200), which makes the demo 1.4x faster, and since
session 7 the preconditioner is assembled in numba (the quasi-static relaxations' refresh
1.5x faster) and capped relaxations that are still rearranging are extended. Each of these
changes the rounding or the path of the relaxations, so every number above is a different
realization of the same physics than the one before the change. Every study table in this
report was re-measured after them (the grip and localisation tables after the first).

**Capped relaxations.** Most relaxations that reach `solver.max_iter` are in the frictionless
control. Run alone (seed 1: rod-rod mu = 0, compress to 0.6, P2 to 2 and 3 l), 11 of its 14
relaxation rounds were capped, against 2 of 12 with the plates' and floor's friction off
too; on the capped state after the compression, switching only the plates' friction off
lets it converge in the third round of 10 k iterations (floor friction off: not in four). The residual sits on a few nodes next to a junction whose rods have folded
together (nodes 135, 138 and 142 beside junction 3). A loop of radius 0.02 l round each of
them, the other nodes held, picks up 0.9-4 x 1e-8 J of work (comparable to |F| x radius) in
one step: the frictionless contact energy jumps there. The cause is the rest-distance rule:
a node-segment pair that touches in the pristine network (next to a junction) gets a
reduced contact distance for that segment only, so in the crook of a bend beside it the two
flanks have different distances and the joint term cannot cancel both
(`tests/test_energy.py`, strict xfail: 0.13 k_n r^2/2 against 3.5e-5 with equal distances).
Plate friction only holds the cluster where the jump is. A fix was tried: per-entry
distances at the segment's two nodes (the smaller of its own and its rod-neighbour's
there), interpolated along the segment, with the force of the distance's gradient. It made
the crook conservative (6.5e-4 against 0.50 k_n r^2/2) and the control converge (0 of 11
rounds capped, 4.5 k evaluations against 111 k), but the interpolated distances are shorter
along segments next to a cut pair, and the seed-2 demo then tripped the pass-through guard
in an indentation; reverted. The node-node hand-over next to a cut pair also needs the two
nodes' distances to agree (second strict xfail).

### Localisation (claim 7)

On a sample wide enough to constrain D (localisation study: 16 x 5 cells, the demo's punch
and motion, 3 seeds):
- **Elastic state.** D = 0.25 +- 0.02 mm, with at least 19 D of free surface beside the punch.
- **Plastic state (gamma = 0.6).** The punch pushes down the whole top. The paper-form D is
  0.69, 0.02 and 0.59 mm, with errors of 26-130 %. The free-amplitude D is 4.2 mm, 7.2 mm and
  1.7 m (a flat profile), with A = 0.24-0.33 I_c. The dents scatter: I_d/I_c = 0.088,
  -0.027, 0.23.

Quasi-statically (same sample, seeds 1 and 2, throwaway script, before the chunking change)
the ordering is the same:
- **Elastic state.** The surface beside the punch barely follows it: A = 0.15-0.20 I_c, with a
  free-amplitude D of 0.67-0.69 mm, so the paper-form fit gives 0.035-0.039 mm.
- **Plastic state.** The surface beside the punch follows it down: A = 0.62-0.72 I_c, with a
  free-amplitude D of 0.59-0.76 mm and a paper-form D of 0.39-0.55 mm. The dents stay:
  I_d/I_c = 0.13 and 0.08.

So the simulation does not reproduce D(plastic) < D(elastic).

This is consistent with the following picture, which was not tested further. At gamma = 0.6
the 2D honeycomb is a compacted layer (rod area fraction 0.7-0.9 over most of the height, less
in the bottom band) that spreads the punch's load across the sample. At gamma = 0.1 the open
cells under the punch collapse locally. The demo's plastic dents depend on its narrow sample,
whose plates are about 1.5 l from the punch's edges at gamma = 0.6.
"""
