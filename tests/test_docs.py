"""The documentation stands on its own: every link of the README and the docs/ pages leads to a file
of the repository and a heading that exists, the README reaches the model, config and table pages
directly, and nothing points outside the repository."""

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", ROOT / "config" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"\]\(([^)\s]+)\)")


def anchors(page: Path) -> set[str]:
    """GitHub's anchors of a page's headings: lower case, punctuation but '-' and '_' dropped,
    spaces as hyphens (outside code blocks)."""
    text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
    headings = re.findall(r"^#{1,6} (.+)$", text, flags=re.M)
    return {re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-") for h in headings}


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_every_link_leads_to_a_file_and_heading(page):
    # Reference: the files and headings themselves.
    text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
    for target in LINK.findall(text):
        if re.match(r"[a-z]+://", target):
            continue
        path, _, anchor = target.partition("#")
        linked = (page.parent / path).resolve() if path else page
        assert linked.is_file(), f"{page.name}: link to {target}: no such file"
        assert ROOT in linked.parents, f"{page.name}: link to {target} leaves the repository"
        if anchor and linked.suffix == ".md":
            assert anchor in anchors(linked), f"{page.name}: link to {target}: no such heading"


def test_anchors_are_githubs():
    # Reference: the anchors GitHub gives these headings (as its rendered pages show).
    got = anchors(ROOT / "docs" / "model.md")
    assert "4a-drive-and-coast-flanks-with-their-own-mesh-parameters" in got
    assert "4-exact-mesh-model-from-loaded-tooth-contact-analysis-eqs-2028" in got


def test_readme_reaches_each_equation_table_and_option_in_two_clicks():
    # The README links each reference page; each page opens with an index of its sections.
    readme = ROOT / "README.md"
    links = {t.partition("#")[0] for t in LINK.findall(readme.read_text(encoding="utf-8"))}
    pages = ("model", "config", "tables", "numerics", "accuracy", "performance")
    for page in (f"docs/{name}.md" for name in pages):
        assert page in links, page
        index = (ROOT / page).read_text(encoding="utf-8").split("\n## ")[0]
        assert len(LINK.findall(index)) >= 3, f"{page} has no index of its sections before the first section"


def test_nothing_points_outside_the_repository():
    # The product never cites the team's spec or machine paths: every tracked text file.
    files = subprocess.run(["git", "-C", str(ROOT), "ls-files"], capture_output=True, text=True).stdout.split()
    if not files:
        pytest.skip("not a git checkout")
    outside = re.compile(r"MODEL\.md|\.\./shared|/work/")
    for name in files:
        path = ROOT / name
        if name == "tests/test_docs.py":  # holds the pattern itself
            continue
        if path.suffix not in (".py", ".md", ".yaml", ".smk", ".rst", ".toml", ".txt", "") or not path.is_file():
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        assert not outside.search(text), f"{name}: {outside.search(text).group(0)}"


def schema_keys(node, defs, seen=()) -> set[str]:
    """Every property name the config schema allows, through $ref, allOf/if/then and nesting."""
    keys = set()
    if isinstance(node, dict):
        ref = node.get("$ref", "")
        if ref.startswith("#/$defs/") and ref not in seen:
            keys |= schema_keys(defs[ref.split("/")[-1]], defs, (*seen, ref))
        for name, sub in node.get("properties", {}).items():
            keys.add(name)
            keys |= schema_keys(sub, defs, seen)
        for word in ("additionalProperties", "items", "then", "if"):
            keys |= schema_keys(node.get(word), defs, seen)
        for sub in node.get("allOf", []) + node.get("oneOf", []):
            keys |= schema_keys(sub, defs, seen)
    return keys


def test_config_page_documents_every_schema_key():
    # Reference: the schema the config is checked against; a key added there must be documented.
    import yaml

    schema = yaml.safe_load((ROOT / "gearpipe" / "schemas" / "config.schema.yaml").read_text(encoding="utf-8"))
    page = (ROOT / "docs" / "config.md").read_text(encoding="utf-8")
    keys = schema_keys(schema, schema["$defs"])
    assert {"steps_per_period", "youngs_modulus", "mean_point", "run_studies"} <= keys  # the walk reaches them
    missing = sorted(k for k in keys if f"`{k}`" not in page and f".{k}`" not in page)
    assert not missing, f"docs/config.md does not document {missing}"
