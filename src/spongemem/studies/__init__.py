"""Parameter studies behind the demo report (issue 3): frictional grip and dent localisation.

Each is a script, ``python -m spongemem.studies.grip`` / ``python -m spongemem.studies.localisation``,
that prints the machine and sizes and writes a Markdown table; the tables shipped in
``results/`` were made by exactly those commands and go into the demo's report.
"""
from __future__ import annotations

from importlib import resources


def shipped_tables() -> str:
    """The shipped study tables (Markdown), headings demoted to fit into a report."""
    parts = []
    for name in ("grip.md", "localisation.md"):
        p = resources.files(__package__) / "results" / name
        if p.is_file():
            parts.append(p.read_text().replace("# ", "### ", 1))
    return "\n\n".join(parts)
