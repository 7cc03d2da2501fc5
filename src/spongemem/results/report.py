"""A short Markdown report of a run directory: the table of cycles, the compression
observables, the erase checks and the figures."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from spongemem.analysis.claims import (claims_markdown, evaluate, free_surface, pristine_width,
                                       profile_bin)
from spongemem.analysis.observables import dent_profile
from spongemem.analysis.surface import surface_sag
from spongemem.results.rundir import cycle_energy


def _mm(v):
    return "-" if v is None or not np.isfinite(v) else f"{v * 1e3:.3f}"


def _g(v, fmt="{:.4g}"):
    return "-" if v is None or (isinstance(v, float) and not np.isfinite(v)) else fmt.format(v)


def cycle_table(run) -> list[list[str]]:
    """Rows of the cycle table (strings; lengths in mm, forces in mN, energies in nJ)."""
    cyc = run["cycles"]
    motion = cyc.get("motion", [""] * len(cyc["index"]))    # (files before session 18)
    bin_ = profile_bin(run)
    rows = []
    for c in range(len(cyc["index"])):
        Ic, Ids = float(cyc["I_c"][c]), float(cyc["I_d_surface"][c])
        D = float(cyc["D"][c])
        # a decay within one profile bin is not resolved: only the bound means anything
        D_txt = f"< {_mm(bin_)}" if D < bin_ else _mm(D)
        rows.append([str(int(cyc["index"][c])), str(cyc["protocol"][c]), str(cyc["indenter"][c]),
                     f"{cyc['gamma'][c]:.3f}", f"{cyc['mu'][c]:g}", str(motion[c]) or "-",
                     _mm(Ic),
                     _mm(float(cyc["I_d_force"][c])), _mm(Ids),
                     _g(Ids / Ic if Ic > 0 else None, "{:.3f}"),
                     _sig(float(cyc["dissipated_energy"][c]) * 1e9), D_txt,
                     _sig(float(cyc["F_max"][c]) * 1e3), _sig(float(cyc["F_min"][c]) * 1e3)])
    return rows


def _budget_lines(run) -> list[str]:
    """The energy budget of each cycle (:func:`~spongemem.results.rundir.cycle_energy`), for
    runs that record energies."""
    cyc = run["cycles"]
    rows = [(c, cycle_energy(run, c)) for c in range(len(cyc["index"]))]
    if not any(np.isfinite(e["friction"]) for _, e in rows):
        return []
    out = ["", "Where each cycle's work went (nJ; over the cycle's records: friction and viscous "
           "dissipation, viscous including the numerical damping; stored: the change of "
           "elastic, contact, gravity and kinetic energy, > 0 locked into the dent; the work of "
           "plates and punch, not booked for quasi-static jumps; unbooked: that work less the "
           "rest, what the relaxations ending each move took out (FIRE's quenching); dE, the "
           "loop area, is the punch's part of the work):", "",
           "| cycle | protocol | motion | I_c (mm) | dE | friction | viscous | stored | work | "
           "unbooked |", "|---|---|---|---|---|---|---|---|---|---|"]
    motion = cyc.get("motion", [""] * len(cyc["index"]))
    for c, e in rows:
        out.append(f"| {int(cyc['index'][c])} | {cyc['protocol'][c]} | {motion[c] or '-'} | "
                   f"{_mm(float(cyc['I_c'][c]))} | "
                   + " | ".join(_sig(v * 1e9) for v in (float(cyc["dissipated_energy"][c]),
                                                       e["friction"], e["viscous"], e["stored"],
                                                       e["work"], e["unbooked"])) + " |")
    return out


def _sig(v, n: int = 4) -> str:
    """``v`` to ``n`` significant digits in fixed point (12650, 933.7, 0.04166; no exponent
    between 1e-4 and 1e9), '-' where it is missing."""
    if v is None or not math.isfinite(v):
        return "-"
    if v == 0:
        return "0"
    e = math.floor(math.log10(abs(v)))
    if not -4 <= e < 9:
        return f"{v:.{n - 1}e}"
    return f"{v:.{max(0, n - 1 - e)}f}"


HEADER = ["cycle", "protocol", "indenter", "gamma", "mu", "motion", "I_c (mm)",
          "I_d force (mm)", "I_d surface (mm)", "I_d/I_c", "dE (nJ)", "D (mm)", "F_max (mN)",
          "F_min (mN)"]


def _overlap_lines(run) -> list[str]:
    """The largest rod-rod overlap of the run (fraction of r), where it happened, and how often
    the 5 % of r of the engine's validation runs was exceeded: a penalty contact this deep
    adds compliance the rods do not have."""
    ser, at = run.get("series", {}), run.get("attrs", {})
    ov = np.asarray(ser.get("max_overlap", []), float)
    if not ov.size or not np.isfinite(ov).any():
        return []
    k = int(np.nanargmax(ov))
    names = list(at.get("phases", []))
    ph = int(ser["phase"][k]) if "phase" in ser else -1
    where = f"gamma = {float(ser['gamma'][k]):.2f}" + (f", {names[ph]}" if 0 <= ph < len(names)
                                                        else "")
    return [f"- largest rod-rod overlap {100 * ov[k]:.1f} % of r ({where}); above 5 % of r in "
            f"{int(np.sum(ov > 0.05))} of {ov.size} records (95th percentile "
            f"{100 * np.nanpercentile(ov, 95):.1f} %)"]


def _wide_lines(run, wide) -> list[str]:
    """The report's section on the wide-sample run ``wide`` (a folder of ``run``)."""
    net = wide["summary"]["config"].get("network") or {}
    rel = Path(wide["dir"]).relative_to(Path(run["dir"]))
    x = np.asarray(wide["x"], float)
    L0 = pristine_width(wide)
    lines = [f"## The wide sample ({rel}/, claim 7)", "",
             f"The dent's decay length D on {net.get('nx')} x {net.get('ny')} cells of the same "
             f"network (L0 = {_mm(L0)} mm), one cycle in each state from the "
             f"pristine network; its own run directory and report: [{rel}/report.md]"
             f"({rel}/report.md).", "",
             "| cycle | gamma | I_c (mm) | I_d/I_c | D paper form (mm) | D free amplitude (mm) "
             "| A / I_c | free surface / D | largest rise beside the punch (I_c, at mm) |",
             "|---|---|---|---|---|---|---|---|---|"]
    cyc = wide["cycles"]
    n = len(cyc["index"])
    free_err = cyc.get("D_free_err", np.full(n, np.nan))    # (files before session 22)
    for c in range(n):
        Ic, D = float(cyc["I_c"][c]), float(cyc["D"][c])
        g = float(cyc["gamma"][c])
        free = float(free_surface(g, cyc["x"][c], cyc["half_width"][c], L0))
        # where the surface beside the punch stands above the reference at the deepest
        # point: material pushed up (pile-up), which no decay h = I exp(-x/D) describes
        dist, h = dent_profile(x, np.asarray(cyc["reference"][c]) - cyc["profile_max"][c],
                               float(cyc["x"][c]), float(cyc["half_width"][c]))
        k = int(np.argmin(h)) if h.size else None
        rise = "-" if k is None else f"{max(-h[k], 0.0) / Ic:.2f}, {dist[k] * 1e3:.2f}"
        lines.append(f"| {int(cyc['index'][c])} | {g:.3f} | {_mm(Ic)} | "
                     f"{_g(float(cyc['I_d_surface'][c]) / Ic, '{:.3f}')} | {_mm(D)} +- "
                     f"{_mm(float(cyc['D_err'][c]))} | {_mm(float(cyc['D_free'][c]))} +- "
                     f"{_mm(float(free_err[c]))} | "
                     f"{_g(float(cyc['A_free'][c]) / Ic, '{:.2f}')} | {_g(free / D, '{:.1f}')} | "
                     f"{rise} |")
    fig = Path(wide["dir"]) / "plots" / "dent_profiles.png"
    if fig.is_file():
        lines += ["", f"![wide_dent_profiles]({rel}/plots/dent_profiles.png)"]
    return lines


NOTES_MARK = "<!-- written by spongemem with report.md; redrawn with it -->"


def write_report(run, figures, extra: str = "", appendix: str = "", wide=None,
                 notes: str = "", claims=None) -> Path:
    """Write ``report.md`` into the run directory and return its path; ``extra`` goes under
    the title, ``appendix`` after the figures (Markdown); ``wide``: a loaded run inside this
    one on a sample wide enough to measure D (the demo's ``wide/``), which decides claim 7
    and gets a section of its own; ``notes``: the run's long notes, written beside it as
    ``notes.md`` (the report links them from its appendix); ``claims``: the run's
    :func:`~spongemem.analysis.claims.evaluate`, when the caller has it already."""
    s = run["summary"]
    lines = [f"# spongemem run: {s['config'].get('name', 'run')}", "",
             f"spongemem {s['version']}. All values SI unless a column says otherwise; "
             "definitions in shared/CONVENTIONS.md.", ""]
    if extra:
        lines += [extra, ""]
    comp = s["compression"]
    lines += ["## Compression", "",
              f"- gamma_c = {_g(comp.get('gamma_c'), '{:.3f}')}",
              f"- plateau stress = {_g(comp.get('plateau_stress'))} Pa",
              f"- densification onset = {_g(comp.get('densification_gamma'), '{:.3f}')}", ""]
    pk = run.get("packing", {})
    if len(pk.get("gamma", [])):
        k = int(np.argmax(pk["gamma"]))
        phi = pk["phi"][k]
        top = int(np.max(np.nonzero(phi > 0)[0])) if np.any(phi > 0) else 0
        lines += [f"Packing after the compression to gamma = {pk['gamma'][k]:.2f} (rod area "
                  f"fraction per height band of H0/8, floor first; lowest rod surface "
                  f"{_mm(float(pk['bottom'][k]))} mm above the floor"
                  + (f", the underside at most {_mm(float(pk['floor_gap'][k]))} mm above it over "
                     "bands of 2 l" if "floor_gap" in pk else "") + "):", "",
                  " | ".join(f"{v:.2f}" for v in phi[:top + 1]), ""]
        sags = [surface_sag(run["x"], pk["surface"][q]) for q in range(len(pk["gamma"]))]
        # (files before session 22 have no motion column)
        how = [f" ({m})" if m else "" for m in pk.get("motion", [""] * len(sags))]
        lines += ["Top surface after each compression, in the run's order: outer thirds minus "
                  "middle third of its span (> 0: the paper's slight U-shaped depression, SI "
                  "fig. 3a; < 0: a dome): " + ", ".join(f"gamma = {g:.2f}{m}: {_mm(v)} mm"
                                        for g, m, v in zip(pk["gamma"], how, sags)), ""]
    lines += ["## Cycles", "", "| " + " | ".join(HEADER) + " |",
              "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(r) + " |" for r in cycle_table(run)]
    lines += _budget_lines(run)
    lines += ["", "## The paper's claims (issue 3 numbering; n/a: the run has no such cycles)", "",
              claims_markdown(claims if claims is not None else evaluate(run, wide))]
    if wide is not None:
        lines += ["", *_wide_lines(run, wide)]
    er = run["erase"]
    if len(er.get("gamma", [])):
        lines += ["", "## Erase checks (release, then re-compression to the same gamma)", "",
                  "| gamma | old dents | mean dent left (mm) | RMS vs old reference (mm) | "
                  "node RMS after release (mm) |", "|---|---|---|---|---|"]
        for k in range(len(er["gamma"])):
            node = float(er["node_rms"][k]) if "node_rms" in er else None
            lines.append(f"| {er['gamma'][k]:.3f} | {int(er['sites'][k])} | "
                         f"{_mm(float(er['I_d_old_sites'][k]))} | {_mm(float(er['rms'][k]))} | "
                         f"{_mm(node)} |")
    at = run.get("attrs", {})
    if "relaxations" in at:
        lines += ["", "## Solver", "",
                  f"- {at['relaxations']} FIRE relaxations, {at['unconverged_relaxations']} stopped "
                  f"at the iteration cap (worst residual {at['worst_residual_over_force_scale']:.3g} "
                  "x EI/l^2" + (f"; {at['capped_near_tolerance']} of them within 10x the tolerance)"
                                if "capped_near_tolerance" in at else ")")]
        lines += _overlap_lines(run)
        if "precon_stalls" in at:
            lines.append(f"- {at['precon_stalls']} preconditioned relaxations stalled and handed "
                         f"over to FIRE, {at['precon_restarts']} of them far from equilibrium and "
                         "so from the state they began in" +
                         (f"; {at['fire_given_up']} FIRE runs after a stall given up as chattering "
                          "far from equilibrium" if "fire_given_up" in at else ""))
    if at.get("step_costs"):
        lines += ["", "Where the time went (wall time of this run, force evaluations):", "",
                  "| step | type | wall (s) | force evaluations | relaxations (capped) |",
                  "|---|---|---|---|---|"]
        lines += [f"| {k} | {t} | {w:.1f} | {ev} | {rx} ({un}) |"
                  for k, t, w, ev, rx, un in at["step_costs"]]
    lines += ["", "## Figures", ""]
    for p in figures:
        lines.append(f"![{p.stem}](plots/{p.name})")
    if appendix:
        lines += ["", appendix]
    notes_path = Path(run["dir"]) / "notes.md"
    if notes:
        notes_path.write_text(NOTES_MARK + "\n" + notes.rstrip("\n") + "\n")
    elif notes_path.is_file() and notes_path.read_text().startswith(NOTES_MARK):
        notes_path.unlink()         # an earlier report's notes are not this one's (a user's stay)
    path = Path(run["dir"]) / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
