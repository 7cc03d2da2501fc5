"""The demo report's notes. ``report.md`` closes with :data:`SUMMARY` (what the demo is and
where the simulation differs from the paper, in a few lines); the evidence, why the demo
uses its geometry, how the bodies move and what it changes, the seeds, the claims' notes and
the shipped study tables, goes into the run directory's ``notes.md``
(:func:`report_appendix`). Numbers marked with a session are from then; the rest are from
the shipped study tables, which :func:`report_appendix` appends.
"""
from __future__ import annotations

GEOMETRY_NOTE = """\
### Why this geometry

The demo uses a 10 x 5 honeycomb with one rod family vertical (`orientation = "y"`),
l = 0.5 mm, r/l = 0.16, 4 segments per rod, a 2 mm (4 l) flat punch. It was first chosen
(sessions 3-7) from single-seed probes with an earlier rod-rod contact rule, on which only
this honeycomb with thick struts kept dents of more than 0.1 I_c. The networks study
(`python -m spongemem.studies.networks`, table below, rerun in session 23) repeats the
choice with the current engine: the demo's whole protocol (with the quasi-static P2 branch
since session 19; sessions 16-17 ran it without) on 10 x 5 cells of four networks, network
seeds 1-3. The demo's honeycomb holds the most claims (16 of 27 with claim 2 over every
plastic cycle, since session 23; 17 of 27 before, as the seeds study did before claim 7
moved to the wide sample; 14 of 27 before the quasi-static P2, which added claim 9 on all
three seeds; the other networks' counts did not change): it springs back at
gamma = 0.1 (I_d/I_c <= 0.004) and keeps the largest dents at 0.6 (at least 0.13-0.15 I_c
on seeds 1 and 3 over its plastic P2 cycles at the rate and quasi-statically; seed 2's last
quasi-static cycle ends 0.16 I_c above the reference), but it grows 18-33 % taller at 0.6
and part of its underside stands 0.4-1.05 mm off the floor; its top surface there (the bow
under Compression above, seed 1) is flat after a compression at the rate (-0.008 mm) and a
0.75 mm dome after a quasi-static one, where the paper's sponge sags slightly in a U (SI
fig. 3a): the plates' friction holds the ends of a sample that grows upward. Turned by 90
degrees (a rod family along the compression axis, Gibson-Ashby's X2 loading) it stays on the floor (gap
<= 0.05 mm, 5-7 % taller) but its weakest plastic cycle keeps -0.08 to 0.09 I_c (its
quasi-static P2 ends 0.08 I_c above the reference on seeds 1 and 2), its frictionless control keeps up to 0.05 I_c, and
claim 2 fails on every seed (11 of 27; its quasi-static withdrawals grip, -4.0 and
-4.3 mN on seeds 1 and 2). A Voronoi network of the same size floats like the honeycomb
(20-38 % taller), keeps -0.04 to 0.22 I_c in its weakest plastic cycle with frictionless controls up to 0.21 I_c and
shows return-point memory on no seed (6 of 27). The re-entrant (auxetic) honeycomb,
Poisson's ratio -1 at small strain like the paper's sponge, is no better a sponge in 2D (10
of 27): its shear modulus is 1/27 of its Young's modulus (Gibson-Ashby, tested), so between
rough plates it shear-buckles into an arch already at gamma = 0.036-0.055 (gamma_c; the
figure shows it at 0.1), its elastic state keeps or raises dents (I_d/I_c -0.11 to -0.22:
claim 1 fails on all seeds) and it grows 29-34 % taller at 0.6; its P2 cycles show the
paper's return-point memory on 2 of 3 seeds (claim 9; honeycomb x on 2, the demo's
honeycomb on 3, Voronoi on none). At gamma = 0.6 the demo honeycomb's
struts are packed (rod area fraction 0.7-0.9 over the height) and buckled; which stable
configuration a cycle ends in changes with perturbations as small as the recording
interval, so single runs scatter by about 0.1 I_c: compare states over seeds
(`spongemem sweep ... --seeds N`).

**The punch** (indenters study, table below, session 24). The demo's protocol with four
other indenters, seeds 1-3: a flat punch 2 l wide and round ones (the section of the paper's
rod indenter) of diameter 3 l (the issue's capsule prototype, radius 1.5 l), 4 l (the
paper's small 2 mm indenter, SI fig. 1) and 6 l. At gamma = 0.6 the plates stand 6.9 l
apart, so the demo's punch covers 58 % of the compressed width. The demo's 4 l flat punch
holds the most claims (16 of 24 over seeds, claim 7 left out; the others 10-11). It is the
only one that keeps 0.1 I_c at 1 l on any seed (0.151 and 0.104 on seeds 2 and 3; the others
-0.02 to 0.09), and the only one that grips more than a trace (-0.72 and -5.6 mN on seeds 1
and 2; round indenters -0.004 mN once in nine runs, the 2 l flat punch -0.014 mN once in
three). The other indenters bring claim 6 into range on some seeds (2.19 for the 2 l punch
on seed 1; 2.05, 2.39 and 2.12 for the round 3, 4 and 6 l ones on seeds 3, 3 and 1), but
none of them holds claim 2 on any of their twelve runs, and they fail claim 3 on all twelve
and claim 5 on seven. Only the demo's punch holds claims 2 and 6 together, on seed 3, where
claims 3 and 4 fail.

**A shallow punch does not press its whole footprint down** (footprint study, table below,
session 24). The reference surface under the demo's punch at gamma = 0.6 (bins of l/4) is
rough by 1.0-2.3 l peak to valley on seeds 1-3: the tops of the buckled cells. At I_c = 1 l
the punch reaches (within 0.2 l of its face) 47-53 % of its footprint, 9 or 10 of its 19
bins, and lowers the footprint's mean surface by 0.36-0.67 I_c; at 2 and 3 l it reaches
74-100 % and lowers it by 0.57-0.82 I_c (P1 at the rate). Of that mean push, 15-29 % stays
at 1 l and 23-51 % at 2-3 l. The roughness alone does not order the shallow dents: the
smoothest footprint (seed 2, 1.0 l) keeps the most at 1 l (0.151 I_c), but the roughest
(seed 3, 2.3 l) keeps more than seed 1 (0.104 against 0.058). The paper's depths begin at 1
mm, 2 l. Left out of the demo, the 1 l indentation would let claims 2 and 6 hold on seed 1
(seed 2's claim 2 fails anyway, on a quasi-static cycle that ends 0.16 I_c above the
reference). P1 to 2, 2.5 and 3 l gives alpha = 2.29 +- 0.13, 2.25 +- 0.14 and 2.65 +- 0.40
on seeds 1-3, with every dent 0.13-0.39 I_c (a probe of session 24, not shipped). But that
is a power law over a factor 1.5 in depth, and over 2-6 l on the 20 x 10 sample alpha is
2.48-2.70 (dissipation-scale study): the claim would pass by the choice of window. The demo
keeps its 1 l indentation."""


MOTION_NOTE = """\
### How the bodies move, and what it changes

The demo's cycles run at a constant rate, inertial number I_n = 0.05: plates and punch move
at I_n l / T_b, mass-proportional damping 1/T_b takes out the ringing, and a relaxation ends
every move. Its erase check runs quasi-statically (plate jumps of r, depth jumps of l/16,
each relaxed to equilibrium), switched by `solver` steps. `python -m spongemem.studies.motion` runs
the same steps both ways on the demo network (table below). What it and the runs behind this
change showed:

- **Is the compressed sample at rest?** (hold study, table below, session 23.) After the
  demo's compression to 0.6 and its relaxation, the plates and the punch were held and the
  sample ran 50 bending periods of damped dynamics. The demo's 10 x 5 sample keeps its
  plate stress within 3e-5 (seeds 1-3 at the rate) and 4e-6 (quasi-statically): it is at
  rest, no stress drift. The wide 28 x 8 sample of claim 7 is not: one of its two
  relaxations stopped at the iteration cap, and over the hold its plate stress falls by 8 %
  while its underside stands 2.4 mm off the floor. Its plastic D is measured on a packing
  still creeping under the plates (its plastic cycle's relaxations cap too, see the wide
  report), which is one more reason to read claim 7's plastic D as an estimate. More
  iterations do not help: with max_iter = 40 000 instead of 10 000 the same run is bit for
  bit the same (the relaxation that ends unconverged, at 0.11 EI/l^2, stops on its own before
  either cap), so the creep is the packing's, not a cut-short relaxation.
- **At a constant rate the compression carries drag.** Initial modulus 5.2e4 Pa against
  2.7e4 Pa quasi-statically, gamma_c 0.059 against 0.164, and a plateau only 4.6x flatter
  than the initial slope (claim 8 fails there; 7.0x quasi-statically). So the summary's
  compression observables and claim 8 come from a quasi-static compression when the run has
  one as deep as its deepest rate one (here the erase check's).
- **Re-compression after a release.** After a release the network is back within 5e-4 to
  3e-3 l of the pristine one. In the motion study the re-compressed surface matches the
  first compression's within 0.002 l (RMS) at I_n = 0.05, 0.006 l quasi-statically and
  0.006 l with a rate compression and quasi-static indentation, and the fluctuations of the
  fresh loading curve correlate with the first by 1.00, 0.99 and 1.00 (session 14; 1.00,
  -0.40, 1.00 in session 13, when capped relaxations still sat on the crease described
  below; 0.99, 0.89, 1.00 in session 12). Before the contact
  distances followed the material points (session 8) the rate re-compression was chaotic
  (0.10-0.11 l, correlation 0.27), so the demo's erase check runs quasi-statically, with the
  punch in jumps of l/16 (session 12): at the l/8 of the recording two loadings of the same
  packing (node RMS 0.001-0.003 l) differed by 10 % RMS, at l/16, l/32, l/64 and l/128 by
  0.7, 1.4, 0.8 and 5 % (seed 1, the erase steps alone), so l/8 did not resolve the
  quasi-static path, and l/16 is the coarsest jump that did (each halving costs about 12 s
  of the demo). The fluctuation correlation did not converge with the jump: -0.06, 0.96,
  0.72, 0.92 and 0.04 from l/8 to l/128; at l/128 the two curves agree within 0.2 % up to
  0.9 I_c and part at one slip near the end, which the trend over a third of the range
  spreads over the whole residual. Over seeds 1-3 the demo's surface matches within
  0.007, 0.24 and 0.075 l (seed 2 re-buckled into another pattern) and the fluctuations
  correlate by 0.99, 0.99 and 0.96 (seeds table below; 0.97, 0.99, 1.00 in session 13,
  0.96, 0.99, 0.47 in session 12).
- **In 2D the grip needs a rate-compressed sample, and not every one gives it.** The flat
  punch's return force went negative only on samples compressed at the rate: -0.72, 0 and
  0 mN in the demo over seeds 1-3 (-0.74, 0, 0 in session 13), -0.72 mN in the motion study
  at the rate and -1.60 mN there with the same rate-compressed sample indented
  quasi-statically (-1.47 in session 13, -1.63 in session 12, -1.61 in session 11, -1.64
  in session 10, -1.59 in session 9, 0 in session 8);
  the quasi-static sample gave 0. The grip, and most of the stiffness of the plastic loops,
  belong to the packing that a rate compression leaves. Presumably the drag of the moving
  sample compacts it from the plates inward; this was not tested. A quasi-static 2D sample
  shows no grip, which leaves it to the 3D networks, as the issue foresaw. Round indenters
  on rate-compressed samples (grip study, 10 x 4 network) grip at gamma = 0.6 with R =
  0.375 mm (-0.12 mN with indenter mu = 0.5, -0.32 mN with mu = 2), not at R = 0.75 mm,
  and slightly when withdrawn at I_n = 0.01 (-0.03 mN); earlier realizations of the same
  grid had it the other way round, so these are single realizations near the threshold. At
  the paper's gamma = 0.7 three of the four points grip (-2.17 and -1.07 mN with R = 0.375
  mm, indenter mu 0.5 and 2; -0.12 mN with R = 0.75 mm and mu = 2), the packing about ten
  times stiffer under the punch (F_max 95-140 mN against 10-13 mN at 0.6). Until session 22
  the grid's second strain was 0.8, the top of the issue's range, where all four points
  stopped on the pass-through guard (two centrelines within 30 % of their contact
  distance). That strain is beyond this network's full density: the rods would fill at
  least 1.30 of the sample compressed to 0.8 without overlap (r/l = 0.16 struts fill 0.37
  of the pristine sample, which rises by only 30 %), so the compression alone drove
  overlaps to 1.11 r and the plate stress to 2.3 MPa (10 kPa at 0.6) before the punch came
  down. The demo's plastic state, 0.6, lies below it (largest overlap there 13-16 % of r,
  under the punch; the report's solver section gives it).
- **Dents and friction.** Quasi-statically I_d/I_c = 0.131, 0.129, 0.157 (P2 to 2, 2.5 and
  3 l; 0.075, 0.170, 0.186 in session 13, 0.129, 0.128, 0.156 in session 12), and 0.017,
  0.035 with rod-rod mu = 0 (claim 3 misses 0.03 at 3 l). At the rate:
  0.323, 0.362, 0.322, and 0.007, 0.002. Single runs of this buckled packing scatter by
  about 0.1 I_c (`spongemem sweep ... --seeds N` for statistics).
- **The excess of claim 6's exponent is frictional** (the report's energy budget, session
  23). Over the demo's P1 loops (1, 2, 3 l at the rate) the rods', plates' and punch's
  friction dissipates 392, 1990 and 5505 nJ (I_c^2.40), the viscous part (the numerical
  damping; the demo's rods have no Kelvin-Voigt time) 170, 635 and 1125 nJ (I_c^1.74), and
  the dent locks in -34, 383 and 773 nJ of elastic energy, part of the loop area that a
  release gives back. The damping of the rate mode pulls alpha down, not up. Quasi-statically
  the same packing's loops release stored energy (-180 nJ at 2 l: the punch unloads the
  compression's prestress) and friction alone makes them.
- **Dissipation (claim 6) is fitted on indentations into the erased sample**, as the paper's
  fig. 2c-d (P1): the demo's P1 to 1 and 3 l and its first plastic P2 cycle (2 l, the same
  protocol). A later P2 cycle starts from the previous dent and dissipates less, so P2 loops
  alone give 0.3-1.4 (with errors of 0.9-2.3) over their factor 1.5 in I_c (motion study).
  The dissipation study (table below, P1 to 1, 1.5, 2 and 3 l over seeds 1-3) separates the
  motions: at the rate alpha = 2.44, 2.47, 2.35, at or just above the top of the paper's
  1.6-2.4 (2.44, 2.46, 2.33 in session 13, 2.46, 2.47, 2.33 in session 11, 2.44, 2.46, 2.33 in session 10, 2.47, 2.47, 2.33
  in session 9; 2.07, 1.96, 1.95 before the session-8 contact distances), quasi-statically
  3.85, 3.24, 1.67 (3.79, 3.15, 1.66 in session 13). Quasi-static loops to 1 l are nearly
  closed on seeds 1 and 2 (29 and 88 nJ against 516 and 407 nJ at the rate, I_d/I_c <=
  0.07): that packing answers a shallow punch elastically and yields from about 2 l, so over
  1-3 l its exponent measures the onset of yield; on seed 3 it yields from the start (586 nJ,
  I_d/I_c = 0.39) and the exponent is 1.66. At the rate the same onset shows in I_d/I_c
  (0.06-0.07 to 1.5 l, 0.33-0.37 from 2 l on seed 1) and in the local exponents between
  successive depths (2.3, 2.7, 2.3 on seed 1). The paper's 1-18 mm are 2-36 rod lengths, far
  beyond such an onset; whether the quasi-static exponent falls towards 2 at depths of many
  l was not tested (the demo's sample is 7.5 l high). Nor is it the depth relative to the
  sample's height (the demo's 3 l are 40 % of it) or the plates' distance that lifts alpha
  (session 15, same study, at the rate): on a taller sample (10 x 8) alpha = 3.19, 2.67,
  2.94, higher, because it answers shallow punches still more elastically (I_d/I_c <= 0.13
  to 1.5 l on all three seeds, 0.003 on seed 1) and yields later; on a wider one (16 x 5)
  3.08, 1.80, 1.61. The three runs with alpha of 1.6-1.8 all yield from the first depth
  (I_d/I_c = 0.15-0.39 at 1 l: 16 x 5 seeds 2 and 3, seed 3 quasi-statically), and every
  run that first answers elastically (I_d/I_c < 0.07 at 1 l) has 2.4-3.9; yielding from the
  start is not enough (the demo's sample at the rate, seeds 2 and 3: 0.15 and 0.10 at 1 l,
  alpha 2.47 and 2.35). In 2D samples of this size the exponent mostly measures how the
  yield sets in over the first depths, which changes from seed to seed.
- **On a sample four times the demo's** (dissipation-scale study, table below, session 19:
  20 x 10 cells, 15 l high, one indentation from the pristine network to each of 1, 2, 3,
  4.5 and 6 l, so that 6 l is the same 40 % of the height as the demo's 3 l) the exponent
  at the rate over that factor 6 in depth is 2.24, 2.32 and 2.36 on seeds 1-3: claim 6's
  range on all three, where the demo's sample gives 2.43, 2.51 and 2.30 over its factor 3
  (seeds study). It does not settle once the punch is past the onset: from 2 l on it is
  2.70, 2.49 and 2.48, and the exponents between successive depths scatter from 1.4 to
  3.5, depth to depth, as single collapses under the punch come and go; a fit over a wider
  range averages them. The bigger sample also yields later: at the rate seed 1 keeps
  I_d/I_c <= 0.06 up to 4.5 l and 0.31 at 6 l (seeds 2 and 3 from 3 l); quasi-statically
  no seed keeps 0.1 I_c before 6 l (0.18-0.19 there), the loops to 1 l are all but closed
  (4-63 nJ) and the exponent is 3.44, 4.09 and 2.82, rising with depth (2.8 to 4.6 on seed
  1). Quasi-statically compressed, this honeycomb's top cells stay elastic to a depth of
  several l, the taller the sample the deeper (the issue's bonded-sphere model kept a cap
  of intact cells), so the plastic zone under the paper's sponge surface, which dents from
  the first millimetre, has no counterpart here, and a power law over the first few l
  measures where that cap gives way. At the rate the cap is thinner and a factor 6 in
  depth brings the exponent into the paper's range; the demo's sample, which cannot be
  indented deeper than 3 l, stays at its top.
- **The exponent follows the compaction, not the plastic state** (dissipation-strain study,
  table below, session 21: the demo's P1 to 1, 2 and 3 l at gamma = 0.5, 0.55, 0.6 and
  0.65, seeds 1-3, at the rate). Over seeds alpha is 1.93 +- 0.25, 2.16 +- 0.64, 2.41 +-
  0.11 and 3.19 +- 0.47 (mean +- sd): claim 6's range on 3, 2, 1 and 0 of 3 seeds. The
  demo's compression curve densifies from gamma = 0.51; the further past it, the stiffer
  the packing under the punch (at 3 l 3.1-8.3 mN at 0.5, 33-66 mN at 0.65) and the faster
  its force and loop area grow with depth. Where alpha is near the paper's 2 (0.5) the
  dents are weak or come out above the reference (I_d/I_c from -0.54 to 0.18); where every cycle keeps a dent on
  every seed (0.6: 0.06-0.39) alpha is at the top of the range or above it: in this
  packing the paper's two observations meet only at the edge of claim 6 (its struts fill
  0.37 of the pristine sample, far more than a sponge's, and it densifies early).
  Thinner struts densify a little later but lose other claims (throwaway demo runs with
  only r changed, session 21: r/l = 0.12 densifies from 0.545 and gives alpha = 1.79, r/l
  = 0.14 gives 1.55, but neither grips, and neither springs back without rod-rod
  friction: I_d/I_c up to 0.18 and 0.37 at mu = 0, the buckled rods locked by geometry).
- **Return-point memory (claim 9) is quasi-static.** Over network seeds 1-3 (return-point
  study table) the reload of P2 cycle n meets the pristine envelope at I_c^(n-1) within
  7, 4 and 10 % quasi-statically, so claim 9 holds on all three (session 14; within 4-10 %
  on all three in sessions 11 and 12), and on none at I_n = 0.05 (join errors 10, 22, 24 %;
  on seeds 1 and 2 the reload rises above the envelope before). In session 13 the first
  quasi-static reload of seed 1 stayed below the envelope and reached it only past
  I_c^(n-1) (a 31 % join error where the envelope rises by 40 % in one increment); the
  relaxations of that run converge since the crease fix. Over the ten realizations of this
  study so far (the engine's rounding changed six times, the contact distances twice, the
  counting of junction and node-node touches once, the restart of stalled relaxations once)
  that is twenty-seven of thirty quasi-statically and two of thirty at the rate. The envelope is steep there
  (20-30 mN/mm) and fluctuates by about 30 % from rod to rod, so a shift of the reload by
  l/5 in depth is 20 % in force; presumably a punch moving at a constant rate leaves the
  packing shifted by that much (not
  examined further). Nor is it the punch's motion alone: on the rate-compressed sample a
  quasi-static P2 (punch in jumps of l/16 or l/8, session 18) joins within 12-36 % over
  seeds 1-3, as at the rate; the quasi-static packing is what remembers. The paper indents
  slowly (0.1 mm/s) to see the elastic response, so since session 18 the demo runs its
  plastic P2 both ways, in branches of their own: at I_n = 0.05 (claims 2-4 are measured
  there: a quasi-static mu = 0 control keeps 0.035 I_c at 3 l on seed 1, 0.075-0.30 on
  seeds 2 and 3, held by the plates' and floor's friction, and the quasi-static sample
  showed no grip on seeds 1 and 3) and quasi-statically from the pristine network (25 s
  more work; claim 9 is decided on that sequence and reports the rate one beside it).
  Quasi-statically the
  surface after the deepest cycle can also end above the reference (seed 2: I_d/I_c = -0.17
  after the P1 indentation to 3 l of session 10's dissipation study; -0.16 after the P2 to
  3 l of the return-point studies of sessions 8, 11 and 12, 0.28 in session 10's), as if the
  punch unlocked a packing that then expands upward; not examined further.

### Over network seeds

The demo config with network seed 1 (the default), 2 and 3, one run each, is the seeds
study (`python -m spongemem.studies.seeds`, table below: every claim of every run with what
was measured; the same runs as `spongemem demo --seed N`, wide sample included). Since
session 23, with claim 2 over every plastic cycle to 3 l as the issue states (before, its
P2 cycles only), claims 1, 7, 8 and 9 hold on all three seeds, claims 4 and 5 on two,
claims 2, 3 and 6 on one (19 of 27; every other row as in session 22). Claim 2 now fails on
seed 1 at its P1 indentation to 1 l (0.058 I_c; every P2 cycle keeps 0.13-0.36) and holds
on seed 3 by a hair there (0.104). In session 22, with claim 7 on the wide sample, claims
1, 7, 8 and 9 held on all three seeds, claims 2, 4 and 5 on two, claims 3 and 6 on one (20
of 27; every other row as in session 18). In session 18, with the
quasi-static P2 branch, claims 1, 8 and 9 held on all three seeds, claims 2, 4 and 5 on two,
claims 3 and 6 on one, claim 7 on none (17 of 27). The quasi-static P2 decided claim 9 on
all three (join errors 7, 4, 10 %; the rate P2 beside it 10, 22, 24 %), failed claim 2 on
seed 2 (I_d/I_c = -0.163 after its third cycle: the surface ended above the reference) and
gave seed 2 its grip (-5.62 mN, on that cycle's withdrawal). In session 14, as in session
13, without that branch, claims 1, 2 and 8 held on all three seeds, claim 5 on two, claims
3, 4 and 6 on one each, claims 7 and 9 on none (14 of 27; in sessions 11 and 12 claim 5 on
one):

- **Claim 5 (erase)** passes its node test on all three (node RMS 0.0006-0.0025 l) and its
  dent test (1 % left at most), its surface test on seeds 1 and 3 (0.007 and 0.075 l; seed
  2's re-compression buckled into another pattern, 0.24 l), and its fluctuation correlation
  on all three (0.99, 0.99, 0.96; 0.97, 0.99, 1.00 in session 13, 0.96, 0.99, 0.47 in
  session 12, 0.06, 0.99, 0.41 in session 11 with the punch in jumps of l/8, see above): the same packing, within 0.002 l, need not
  repeat which contacts stick and slip near the end of the loading, and one late slip
  moves the correlation across the 0.9 of the criterion, so that claim is a realization on
  the edge (seed 3's rose from 0.47 to 1.00 when the stalled relaxations of its loadings
  began to restart, session 13).
- **Claim 6**: alpha = 2.43, 2.51, 2.30 on the P1 loops (1-3 l): seeds 1 and 2 lie 0.03-0.11
  above the paper's 1.6-2.4 (the dissipation study below has four depths per seed; on a
  sample four times as large, indented to 6 l, 2.24-2.36 at the rate: see above).
- **Claim 7** is measured on the wide sample since session 22 (the localisation study's
  28 x 8 cycles of the same seed). On the demo's own sample it failed on all three seeds
  for want of free surface (1.6-1.9 D beside the punch against the 5 D asked for): there
  the plastic D was below the elastic one by more than their errors on seed 2 (0.21 +-
  0.04 against 0.32 +- 0.03 mm), within them on seed 3; on seed 1 (0.17 against 0.31 +-
  0.03 mm) one erase-check profile left its D unconstrained. The wide samples do not stay
  on the floor at gamma = 0.6 (claim 7 section).
- **Claim 3** fails on seeds 2 and 3 because the frictionless packing keeps dents as large
  as the frictional ones, and what holds them is the plates' and floor's friction: in
  session 8 the same control (rod-rod mu = 0, compressed to 0.6) with every body's friction
  switched off after the compression sprang back (I_d/I_c = -0.006, -0.004 on seed 2;
  -0.005, -0.003 on seed 3), while with only the punch's friction off it kept 0.18, 0.28
  (seed 2); on the small network of `tests/test_memory.py` that is tested and holds with the
  current contact rule. The demo's control keeps the bodies' friction (with frictionless
  plates the sample slides along them and re-buckles, a different experiment), so on this
  narrow sample, plates 1.5 l from the punch's edges, a dent can be held by the friction at
  the plates through an otherwise frictionless network. The paper's block model has only
  rod-rod friction.
- **Claim 9** fails on all three at the rate (join errors 10, 22 and 24 %, seed 1's and 2's
  reloads above the envelope before; see above); quasi-statically it holds on all three. On
  seed 1 the reloads join the envelope within 5 % (2.5 l) and 10 % (3 l), and the one point
  above it lies where the envelope itself drops: the pristine loading slipped from 3.74 to
  3.19 mN between I = 0.49 and 0.60 mm, and the reload to 2.5 l passed there at 4.42 mN
  (1.39x, session 15). The envelope is the raw pristine loading curve (CONVENTIONS.md), so
  its slips count.

**Rounding and the contact distances.** From session 6 to 10 networks of 400 nodes or more
stepped in two work chunks on two threads (then 1.4x faster for the demo), and since session 7 the preconditioner is assembled in numba and capped
relaxations that are still rearranging are extended; each changed the rounding or the path
of the relaxations. Session 8 changed the physics near junctions: rod-rod contact distances
now follow the material points (the smaller of the sum of the radii and
`contact.rest_fraction` = 0.5 of the two points' pristine distance), where before each
node-segment pair had one distance, cut to 0.9 of the pristine distance of the node's owner
segment (0, i.e. no contact, when that segment shared a junction with the other), and every
node counts its own touches. Session 9 changed how touches are counted: a node touching a
junction counts it once (before, once per rod meeting there: a rod tip on a T junction felt
4x one contact), and a touch of two nodes, which both count, is weighted by how deep each
lies in the other's normal cone so that it counts once (before, twice). Session 10 made the
kernels faster; the bending loop's vectorised atan2 differs from math.atan2 in the last bits,
which changes the rounding again (the demo's seed 1 I_d/I_c moved by at most 0.01). Session
11 numbered the builders' nodes along the rods and the hinges by their middle node (the
order in which forces are summed), and networks below 1200 nodes, the demo's among them, step
in one chunk again (`Simulation.NODES_PER_CHUNK` = 600: with the kernels of session 11 one
chunk steps the demo network in 17.5 us, two in 22 us): the same physics, other rounding.
Session 12 compiled the kernels without fused multiply-add contraction (with it, the process
that compiled the kernels and every later one that loaded them from numba's cache computed
other last bits, so a config's first run differed from its repeats; they now agree bit for
bit, `tests/test_energy.py`), and the erase check's punch moves in jumps of l/16 instead of
l/8. Session 13 restarted stalled relaxations that had left the packing far from
equilibrium, and session 14 smoothed the cut contact distances at the segment ends and
halved the Verlet skin (both below; the skin changes the rows, hence the order of some
sums). The study tables below were re-measured after that (session 14); numbers in this
text marked with an earlier session are from then.

**Capped relaxations.** Before session 8 the frictionless control run alone (seed 1: rod-rod
mu = 0, compress to 0.6, P2 to 2 and 3 l) had 11 of its 14 relaxation rounds capped (111 k
evaluations). Its residual sat on nodes beside a junction whose rods had folded together,
and a loop of radius 0.02 l round each of them, the other nodes held, picked up
0.9-4 x 1e-8 J of work in one step (comparable to |F| x radius): the frictionless contact
energy jumped there, where one flank of a crook had a cut distance and the other not, and
where a node-node touch was handed between two nodes whose distances differed (the joint
tests of `tests/test_energy.py`: 0.50 and 0.5-0.7 k_n r^2/2). With the distances of the
material points and every node counting its own touches those tests gave at most 2e-3 (now,
with junctions and node-node touches counted once, 2e-4, and they fail above 2e-3), and
the same loops round the nodes that carry the capped residuals pick up at most 5e-10 J
(|F| x radius is 1-3e-7 J there). After session 8 the control
alone capped 4 of 13 rounds (41 k evaluations); the whole demo capped 4 of 230
relaxations on seed 1 in sessions 8 and 9 (13 before), 2 and 3 on seeds 2 and 3 (3 and 3
in session 9); since the finer erase-check jumps of session 12, 6 of 290, and none since the crease fix
of session 14 (below: what held the last of them back was a crease of the contact energy
where a cut contact distance met a segment's end; the plates and floor keep their friction
in the control). With `rest_fraction` = 0.9 the fused material
of the junctions repelled once compressed by a tenth, a second, stiff junction spring:
the demo (seed 1, before the preconditioner fix of session 8) capped 23 relaxations and
its frictionless control kept 0.22 I_c at 3 l.

**Stalled preconditioned relaxations (session 13).** In the erase check's first quasi-static
loading (seed 1) three successive relaxations ended capped at 0.45-0.6 x EI/l^2, a
residual spread over nodes deep in the packing, while F_ind crept by 5 % over twelve more
rounds of 10 k evaluations: the preconditioned steps had stalled, and FIRE, which then went
on from there, converged in none of them (nor dynamic relaxation); from the state each
relaxation began in, FIRE converged in two of the three (and dynamic relaxation in one).
Contacts had slid along the preconditioned path (10-28 sliding against 2 on FIRE's), and
the packing they left was no equilibrium. A stall whose FIRE hand-over still ends more than
100 tolerances off equilibrium now starts FIRE again from where the relaxation began
(`precon.RESTART`; 11 restarts in the demo, the report's solver section counts them): that
loading's relaxations all converge, its peak force is 3.47 mN against 4.05 mN before, and
the demo caps 6 of 290 relaxations (9 before), for 5 % more force evaluations. Restarting
at every stall instead (FIRE from the start with the rest of the budget) also converged
those three, but made the re-compression follow another path than the first compression
(surface RMS 0.03-0.06 l against 0.003 l, fluctuation correlation 0.23-0.67): a stall, and
with it the relaxation method, then depends on the last bits of the state.

**A crease in the contact energy (session 14).** What held most of those back was found in
the frictionless control: its capped relaxations (1e5 tolerances after 20 k evaluations)
sat on a rod stub beside a junction, whose tip lay in the crook of the next rod. Its
contact energy was continuous but its force jumped by 2.9 mN (40 % of the tip's contact
force) where the tip's closest point passed the corner of that rod: the contact distance
there is cut by the rest rule and followed the material point at the closest point's
parameter t, whose slope along the segment does not vanish at its end, while the corner
node's distance has none. FIRE sat on the crease with its step at the minimum. The
material point is now taken at S(t), equal to t to within 5 % of the segment with zero
slope at both ends (`geometry.end_flat`, tested: the force along a path through such a
transition jumped by 10 % before). The demo now caps none of its 290 relaxations (6
before), 9 preconditioned ones stall (20) and none restarts (11); the erase check's
loadings take 8.7 k force evaluations each (31-67 k), and the whole demo runs in 91 s
(115-138 s). Two more changes of that session: FIRE after a stall gives up when it is 1000
tolerances off equilibrium and has not halved its residual in 2000 iterations
(`precon.CHATTER`; none did in the demo since the fix), and the Verlet skin is half a rod
radius (`Simulation.SKIN`; a radius before), which cuts the demo's list rows per node from
6.9 to 4.2 and its compressed step from 87 to 66 us. Every record also carries its
relaxation residual, and claim 5 compares the two loadings over the records in
equilibrium (all 33 of seed 1's since the fix; before it, 3 capped records at the deepest
point, off by 0.5 mN on 3.9 mN, turned the fluctuation correlation from 0.99 to -0.21).

### Localisation (claim 7)

The demo's sample is too narrow to measure D (1.6-1.9 D of free surface beside the punch at
gamma = 0.6, against the 5 D the claim asks for). So since session 22 the demo also runs a
wide sample (`wide/`, section above): the same honeycomb, rods, punch and motion on 28 x 8
cells (L0 = 24.2 mm, 3.8 mm of free surface beside the punch at gamma = 0.6), one cycle to 2
l at gamma = 0.1 and one at 0.6, each from the pristine network, and claim 7 is measured
there (about 40-50 s more demo: 95-111 s in all, 50-59 s with `--no-wide`). These are the 28 x
8 cycles of the localisation study, which measures D on samples 28 cells wide, 5 and 8 cells
high, five network seeds (table and figure below, rerun in session 22 with the free fits'
errors, on one thread as the demo's wide run, so that its 28 x 8 seed-1 rows are the demo's
wide run and every other number is session 15's; on two threads networks of over 1200 nodes step
in two chunks, whose sums round otherwise, and 28 x 5 seeds 1 and 4 at gamma = 0.6 ended in
other configurations, D = 0.30 and 0.73 mm against 1.45 and 1.76); a
throwaway run (session 15) repeated the 28 x 8 cycles quasi-statically. What they show: at
the demo's rate the 28 x 8 sample gives the paper's ordering; quasi-statically the same
sample is squeezed up off the floor and gives the reverse; a thinner one bends as a layer.
The wide plastic cycle is the least converged of the demo's (seed 1: 5 of its 7 relaxations
stop at the iteration cap, up to 1100 tolerances off, 0.36 EI/l^2 at worst, where the demo's
own sample caps none): its packing creeps in stick-slip under the punch. With four times the
cap (40 k iterations, session 22, a throwaway run) 3 still cap (0.96 EI/l^2) and D = 0.12 +-
0.08 mm (free amplitude 0.18 mm, A = 0.60 I_c) against 0.16 +- 0.07 mm (0.18 mm, 0.85 I_c):
the ordering does not hang on it. Nor is the plastic profile an exponential decay beyond its
first bins: at the deepest point the surface beside the punch stands up to 1.10 I_c above
the reference, 2.7 mm from its edge (seed 1; the elastic one at most 0.23 I_c, 9.1 mm out,
by the plate), material pushed up beside the punch (the wide section's last column; the
study's figure, clipped at -0.6, has such points within 3 mm of the plastic punch on the 28
x 8 sample, few of the elastic). The paper-form D measures how sharply the surface leaves
the punch, which is what the paper's "more localised" compares; the free-amplitude D is
constrained only where the profile decays (its errors in the table).

- **28 x 8 at the demo's rate: the paper's ordering.** Paper-form D =
  0.34-0.69 mm (median 0.40) in the elastic state and 0.013-0.22 mm (median 0.071) in the
  plastic one, with 14-290 D of free surface: smaller by more than the two fits' errors on 4
  of 5 seeds (on the fifth the plastic fit does not constrain D: 0.013 +- 1.27 mm; on seeds 2
  and 4 it is under the 0.117 mm profile bins, a bound); the free-amplitude fits put it
  lower on 4 of 5, by more than their errors on 2 (seeds 1 and 3; on 2, 4 and 5 the plastic
  free fit does not constrain D, +- 1.1-5.6 mm). At gamma = 0.6 the sample's underside stands
  0.46-2.0 mm (1-4 l) above the floor somewhere along its width (floor gap column; seed 1
  over a cavity under the middle, where the punch comes down), against 0.06-0.21 mm at
  gamma = 0.1; the demo's own 10 x 5 sample, compressed at the rate, has 0.40, 0.40 and 1.05
  mm on seeds 1-3 (16 x 5: 0.52-0.74 mm, 10 x 8: 0.11-0.58 mm). Further from the punch the plastic surface is not quiet: more
  than 2 l from its edge it lies 0.15-0.39 I (RMS) off the reference on 4 of 5 seeds, up and
  down, the elastic one 0.08-0.12 I, mostly the tail of its decay. Nor does the plastic
  cycle of this sample reliably keep its dent: I_d/I_c = -0.35, 0.43, 0.005, 0.30 and 0.08
  on seeds 1-5 (seed 1, the demo's, ends with the surface above the reference), so on
  the wide sample the paper's localisation and its memory do not meet in one cycle; the
  memory claims are measured on the demo's own sample.
- **Is 28 cells wide enough? (session 22, throwaway probes: the demo's wide config with
  16 and 40 cells, seeds 1-5, the plastic state at 40 on seeds 1-3.)** The elastic D grows
  from 16 to 28 cells and then stays: 0.22-0.26 mm (median 0.25) on 16 x 8, 0.34-0.69
  (0.40) on 28 x 8, and 0.35-0.46 mm on the three 40 x 8 samples that stay flat; the other
  two arch as a layer, as 28 x 5 does (D = 1.9 and 3.8 mm, I_d/I_c -0.12). The plastic D
  is 0.006-0.33 mm on 16 x 8 (median 0.17; seed 2 unconstrained), 0.013-0.22 (0.071) on 28
  x 8, and 0.018 (unconstrained), 0.41 and 0.12 mm on 40 x 8. Counted with claim 7's rule,
  the ordering holds on 2 of 5 seeds at 16 cells, 4 of 5 at 28 and 3 of 3 at 40. So 16
  cells is too narrow for the elastic decay, although it has 20-24 D of free surface
  beside the punch; the plates still confine it. The wide sample is 28 cells for that
  reason; the claim's 5 D of free surface is necessary, not sufficient.
- **28 x 8 quasi-statically: the reverse ordering, on a floating sample.** Compressed
  quasi-statically to 0.6 the sample is squeezed upward between the plates and held there by
  their friction: H = 15.5-15.9 mm (7.2-8.2 mm at the rate; turning the inclined walls upright
  alone would give about 9 mm), its whole underside 4.9-5.3 mm above the floor. Plastic D =
  1.0-1.2 mm on all five seeds (A = 0.57-0.86 I_c, I_d/I_c = 0.05-0.09, 3.2-3.8 D of free
  surface), elastic D = 0.08-0.40 mm (A = 0.26-0.39 I_c): the plastic dent is the wider.
- **28 x 5 at the rate: no ordering, a bending layer.** A layer 6.5 times wider than high
  arches already at gamma = 0.1 on two of five seeds (floor gaps 2.3 and 3.1 mm, against
  0.04-0.21 mm on the others; seed 3's surface 3.4 mm high at the plates and 6.0 mm in the
  middle before the punch came down; D = 4.6-5.7 mm, the whole layer bending), and on all
  five at 0.6 (floor gaps 1.5-2.3 mm); every cycle left the surface above the reference
  (I_d/I_c down to -0.13 at 0.1, -0.02 to -0.36 at 0.6), and D scattered from 0.006 to 1.8 mm
  (median 0.70, against 0.21 elastic).
- **Earlier, narrower samples.** On 16 x 5 (sessions 9-14, 2.4-8.8 D of free surface at 0.6)
  the plastic D was 0.20, 0.49 and 0.73 mm against 0.25 +- 0.02 mm elastic, and
  quasi-statically (16 x 5, seeds 1 and 2, before session 8) the surface beside the punch
  followed it down (A = 0.62-0.72 I_c). The demo's 10 x 5 sample compressed to 0.6 at the
  rate rests on the floor in the middle, under the punch, and its underside stands up to 0.40
  mm above the floor beside the left plate (lowest underside per 1 mm band: 0.40, 0.18, 0,
  0.09 mm; 0.53 mm somewhere along it quasi-statically); its surface rises from 3.75 mm to
  4.4 mm (rate) and 4.9 mm (quasi-statically).

So the paper's ordering appears in the simulation at the demo's rate on a sample wide and
high enough (28 x 8, 4 of 5 seeds), and not in general: why the quasi-static and the thin
samples differ is that a regular honeycomb has Poisson's ratio +1. Compressed between plates
it grows upward, and a wide sample buckles as a layer or is squeezed up off the floor (its
weight is small against the plates' friction at mu = 0.5). The paper's sponge gets shorter
when compressed (SI: a negative Poisson's ratio) and keeps sitting on the table. In this 2D
honeycomb the profile of a wide sample is then that of an arched or floating layer, whose
ordering depends on how it was compressed; the narrow demo sample leaves no room to measure
it. A Voronoi network is no way out (throwaway probe, one seed, 24.2 x 6.25 mm, r = 80 um,
the demo's punch): at the rate D = 0.34 +- 0.06 mm elastic against 0.19 +- 0.05 mm plastic
(floor gap 0.95 mm at 0.6), quasi-statically it floats too (H = 15.3 mm, floor gap 4.6 mm)
and the plastic D is 0.89 +- 0.12 mm; a 2D isotropic foam also has a Poisson's ratio near
+1. A re-entrant (auxetic) honeycomb is no way out either (session 16, throwaway probes at
the demo's rate, 30-degree cells, walls 2 l): its shear modulus is 1/27 of its Young's
modulus, and between rough plates it shear-buckles into an arch before gamma = 0.1. On 28 x 8
cells (seeds 1-5) the elastic state already stands 2.0-2.4 mm off the floor, D scatters from
0.25 to 2.2 mm at 0.1 and from 0.14 to 0.54 mm at 0.6 with no ordering, and every elastic
cycle leaves the surface above the reference (I_d/I_c -0.03 to -0.20); on a square sample of
20 x 23 cells (17.3 x 17.3 mm) seed 1 gave D = 0.19 +- 0.11 mm at 0.1 (I_d/I_c 0.38, floor
gap 1.06 mm) against 0.055 +- 0.013 mm at 0.6, and seed 2 0.37 +- 0.16 mm at 0.1 (I_d/I_c
-0.13). The demo's honeycomb on that square sample (session 17, seeds 1 and 2) sits on the
floor at 0.1 (gap <= 0.01 mm, D = 0.77 +- 0.06 and 0.68 +- 0.05 mm, 9-10 D of free surface)
and at 0.6 gives D = 0.019 +- 0.011 and 0.024 +- 0.015 mm, the paper's ordering, but keeps
no dent there (I_d/I_c 0.001 and 0.005; 19.5 mm high, floor gap 0.18-0.42 mm): the punch's
2 l sink into a column 2.8 times higher than wide without moving the surface beside it. The
study costs about 9 minutes
(`python -m spongemem.studies.localisation`); the quasi-static repeat about 25 minutes
(`state(8, gamma, seed, work, mode="quasistatic")` of that module, seeds 1-5).
"""


SUMMARY = """\
## What the demo is, and where it differs from the paper

- **Sample.** A 2D honeycomb of 10 x 5 cells with one rod family vertical, l = 0.5 mm,
  r/l = 0.16 (struts thick enough to touch once buckled), 4 segments per rod, a 2 mm flat
  punch, gravity on, rod-rod mu = 0.5. Of the four networks tried (the honeycomb in both
  orientations, Voronoi, re-entrant) it holds the most of the paper's claims over network
  seeds. Its struts fill 0.37 of the sample, far more than a sponge's, and it densifies from
  gamma of about 0.5.
- **Motion.** Cycles at a constant rate (inertial number 0.05); the erase check and a second
  plastic P2 quasi-statically (each move a jump, relaxed), as the paper's slow indentation:
  return-point memory (claim 9) shows there.
- **Claim 7** is measured on the 28 x 8 sample in `wide/` (its own report): the demo's
  sample leaves too little free surface beside the punch to constrain D.
- **Where it differs.** Shallow indentations into the freshly compressed plastic sample
  spring back: this packing answers a punch of about 1 l elastically and yields from about 2
  l (the paper's sponge dents from the first millimetre, 2 l). At 1 l the punch reaches
  about half its footprint, on a surface rough by 1.0-2.3 l (footprint study). That is what
  claim 2 meets at its P1 indentation to 1 l, and what lifts the dissipation exponent (claim
  6) above 2: over 1-3 l it measures the onset of that yield. On a sample four times larger,
  indented to 6 l, the exponent is 2.24-2.36 (seeds 1-3), in the paper's range. The excess
  is frictional: the friction part of the loops grows as I_c^2.40, the viscous part
  (numerical damping) as I_c^1.74 (the energy budget above). Other network seeds hold other
  subsets of the claims (the seeds study); other indenters, flat or round, hold fewer (the
  indenters study).
- **At rest?** Held for 50 bending periods after its compression, the demo's sample keeps
  its plate stress within 3e-5 (hold study); the wide sample of claim 7 loses 8 %: it is
  still creeping when its D is measured.
- The evidence for all of this, the studies' tables and how to rerun them are in
  [notes.md](notes.md).
"""


def report_appendix() -> str:
    """The demo's ``notes.md`` (Markdown): why this geometry, how the bodies move and what it
    changes, the seeds, and the shipped tables of the parameter studies."""
    from spongemem.studies import shipped_tables

    return ("# Notes on the demo: its geometry, its motion and the parameter studies\n\n"
            + GEOMETRY_NOTE + "\n\n" + MOTION_NOTE + "\n\n" + shipped_tables())
