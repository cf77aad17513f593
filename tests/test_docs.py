"""The documentation a newcomer reads: a short README whose Quick start is two commands,
links that resolve, and nothing that points outside the repository."""

import re
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SOURCES = [p for pattern in ("drake_nav/**/*.py", "diagrams/**/*.py", "docs/*.md", "*.md",
                             "models/**/*.yaml", "notebooks/*.ipynb", "ros/**/*.py")
           for p in REPO.glob(pattern)]


def test_the_readme_is_short_and_its_quick_start_is_two_commands():
    text = (REPO / "README.md").read_text()
    assert len(text.splitlines()) <= 200
    quick = text.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```bash\n(.*?)```", quick, re.S)
    assert len(blocks) == 1
    commands = [line for line in blocks[0].splitlines() if line.strip()]
    assert len(commands) == 2
    assert "drake-nav simulate construction_site" in commands[0]
    assert "pytest" in commands[1]


def test_every_relative_link_in_the_docs_resolves():
    for page in [REPO / "README.md", *(REPO / "docs").glob("*.md")]:
        for target in re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", page.read_text()):
            assert (page.parent / target).exists(), f"{page.name} links to missing {target}"


def test_nothing_refers_outside_the_repository():
    offenders = [str(p.relative_to(REPO)) for p in SOURCES
                 if re.search(r"\.\./shared|SPEC\.md|SPEC §", p.read_text(errors="ignore"))]
    assert offenders == []
