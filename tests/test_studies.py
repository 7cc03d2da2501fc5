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
