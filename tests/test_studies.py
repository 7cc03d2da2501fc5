"""The shipped parameter-study tables and figures that go into the demo's report."""
from importlib import resources

from spongemem.studies import STUDIES, copy_shipped_figures, shipped_tables


def test_the_report_links_every_shipped_study_figure_and_the_demo_copies_it(tmp_path):
    res = resources.files("spongemem.studies") / "results"
    pngs = sorted(p.name for p in res.iterdir() if p.name.endswith(".png"))
    assert "localisation.png" in pngs          # the paper's fig. 4c on the wide samples
    text = shipped_tables()
    for name in STUDIES:
        assert (res / f"{name}.md").read_text().splitlines()[0].replace("# ", "### ", 1) in text
    copy_shipped_figures(tmp_path)
    for name in pngs:
        assert f"](plots/study_{name})" in text
        assert (tmp_path / "plots" / f"study_{name}").read_bytes() == (res / name).read_bytes()


def test_the_scale_study_indents_each_depth_once_from_the_pristine_network():
    from spongemem.protocol import parse_config
    from spongemem.protocol.branches import branch_spans, expand
    from spongemem.studies import dissipation_scale as ds

    for _, solver in ds.MOTIONS:
        cfg = parse_config(ds.config(1, solver))
        assert (cfg.network.nx, cfg.network.ny) == ds.CELLS
        ops = expand(cfg)
        spans = branch_spans(ops)
        assert len(spans) == len(ds.I_C)
        depths = [s.I_c for s in cfg.steps if getattr(s, "type", "") == "p1"]
        assert [d[0] for d in depths] == list(ds.I_C) and all(len(d) == 1 for d in depths)
        modes = [s.mode for s in cfg.steps if getattr(s, "type", "") == "solver"]
        assert modes == ([] if solver is None else ["quasistatic"] * len(ds.I_C))


def test_the_strain_study_runs_the_demo_p1_from_the_pristine_network_at_each_strain():
    from spongemem.protocol import parse_config
    from spongemem.protocol.branches import branch_spans, expand
    from spongemem.studies import dissipation_strain as dst

    cfg = parse_config(dst.config(1))
    assert len(branch_spans(expand(cfg))) == len(dst.GAMMAS)
    p1 = [s for s in cfg.steps if getattr(s, "type", "") == "p1"]
    assert [s.gamma for s in p1] == list(dst.GAMMAS)
    assert all(list(s.I_c) == list(dst.I_C) for s in p1)
    assert not any(getattr(s, "type", "") == "solver" for s in cfg.steps)   # the demo's rate


def test_the_demo_wide_sample_is_the_localisation_study_cycle_in_each_state():
    """Claim 7's sample: the demo's network, punch and motion on WIDE_CELLS, one cycle to 2 l
    per state, each branch from the pristine network, as the localisation study's runs."""
    from spongemem.demo import ELASTIC, L, PLASTIC, WIDE_CELLS, demo_config, wide_config
    from spongemem.protocol.branches import branch_spans, expand

    demo, wide = demo_config(seed=3), wide_config(seed=3)
    assert (wide.network.nx, wide.network.ny) == WIDE_CELLS
    assert wide.network.model_dump(exclude={"nx", "ny"}) == demo.network.model_dump(
        exclude={"nx", "ny"})
    assert wide.indenters == demo.indenters and wide.solver.threads == 1
    assert wide.solver.model_dump(exclude={"threads"}) == demo.solver.model_dump(
        exclude={"threads"})
    assert wide.contact == demo.contact
    ops = expand(wide)
    spans = branch_spans(ops)
    assert [[ops[q].kind for q in range(*s)] for s in spans] == [
        ["compress", "indent", "withdraw"], ["reset", "compress", "indent", "withdraw"]]
    assert [s.gamma for s in wide.steps if s.type == "compress"] == [ELASTIC, PLASTIC]
    assert [s.depth for s in wide.steps if s.type == "indent"] == [2 * L, 2 * L]
    # the free surface beside the punch at the plastic strain, 3.8 mm, is over 5 D of the
    # longest decay the demo's own sample showed (0.45 mm)
    L0 = WIDE_CELLS[0] * 3 ** 0.5 * L
    assert 0.5 * L0 * (1 - PLASTIC) - 2 * L > 5 * 0.45e-3


def test_the_indenter_study_runs_the_demo_protocol_with_each_indenter_and_only_that_changed():
    from spongemem.demo import demo_config
    from spongemem.protocol import parse_config
    from spongemem.studies import indenters as ind

    demo = demo_config(seed=2)
    seen = set()
    for name, shape in ind.INDENTERS:
        cfg = parse_config(ind.config(shape, 2))
        assert cfg.steps == demo.steps and cfg.network == demo.network
        assert cfg.solver == demo.solver and cfg.contact == demo.contact
        (i,) = cfg.indenters
        size = i.width if i.shape == "flat" else i.diameter
        seen.add((i.shape, round(size / 5e-4, 9)))
        assert name.startswith(f"{i.shape} {size / 5e-4:g} l")
    # the first row is the demo's own punch
    assert ind.INDENTERS[0][0].endswith("(demo)")
    assert parse_config(ind.config(ind.INDENTERS[0][1], 2)).indenters == demo.indenters
    assert len(seen) == len(ind.INDENTERS)


def test_the_footprint_study_runs_the_demo_p1_alone_with_the_demo_punch():
    from spongemem.demo import PLASTIC, demo_config
    from spongemem.protocol import parse_config
    from spongemem.studies import footprint as fp

    demo, cfg = demo_config(seed=3), parse_config(fp.config(3))
    assert cfg.network == demo.network and cfg.indenters == demo.indenters
    assert cfg.solver == demo.solver and cfg.contact == demo.contact
    (p1,) = cfg.steps
    assert p1.type == "p1" and p1.gamma == PLASTIC and list(p1.I_c) == list(fp.I_C)
