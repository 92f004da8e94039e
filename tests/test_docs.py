"""The documentation cannot go stale silently: the generated options reference
is current, and every link of the README and of docs/ points at a file of the
repository (none outside it)."""
import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def _generator():
    spec = importlib.util.spec_from_file_location("options_reference", ROOT / "scripts" / "options_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_committed_options_reference_is_what_the_schema_gives_today():
    text = _generator().render()
    assert (ROOT / "docs" / "options.md").read_text() == text, \
        "docs/options.md is stale: run scripts/options_reference.py and commit it"


def test_every_option_of_the_schema_has_a_description():
    rows = []
    gen = _generator()
    from sph import scene
    for key, child in scene.SCHEMA["properties"].items():
        rows += list(gen.rows(child, [key]))
    for form in scene.WALL["oneOf"]:
        for key, child in form["properties"].items():
            if key != "type":
                rows += list(gen.rows(child, ["walls", "geometry", "[k]", key]))
    for form in list(scene.VELOCITY_FORMS.values()) + [scene.PERTURBATION]:
        for key, child in form["properties"].items():
            if key != "profile":
                rows += list(gen.rows(child, ["velocity", key]))
    missing = [name for name, _allowed, _default, what in rows if not what]
    assert not missing, f"schema entries without a description: {missing}"


def _documents():
    return [ROOT / "README.md", ROOT / "workflow" / "README.md"] + sorted((ROOT / "docs").rglob("*.md"))


@pytest.mark.parametrize("doc", _documents(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_link_points_into_the_repository_at_a_file_that_exists(doc):
    missing, outside = [], []
    for target in LINK.findall(doc.read_text()):
        if target.startswith("#"):
            continue
        if re.match(r"[a-z]+:", target):
            outside.append(target)
            continue
        path = (doc.parent / target.split("#")[0]).resolve()
        if ROOT.resolve() not in path.parents and path != ROOT.resolve():
            outside.append(target)
        elif not path.exists():
            missing.append(target)
    assert not outside, f"{doc.name}: links outside the repository: {outside}"
    assert not missing, f"{doc.name}: links to files that do not exist: {missing}"


def test_the_readme_is_a_door():
    """Short, and about the code as it stands: its measured results live in docs/findings/."""
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 150
    assert "../shared" not in text


def test_every_pointer_from_code_and_scenes_into_docs_exists():
    """Scenes and docstrings point to their findings (docs/findings/<benchmark>.md): those files exist."""
    pointer = re.compile(r"docs/[\w/.-]+\.md")
    missing = set()
    for folder in ("sph", "validation", "workflow", "scripts", "tests", "config"):
        for path in (ROOT / folder).rglob("*"):
            if path.suffix in (".py", ".yaml", ".smk", ".md") and path.is_file():
                for target in pointer.findall(path.read_text(errors="ignore")):
                    if not (ROOT / target).exists():
                        missing.add(f"{path.relative_to(ROOT)}: {target}")
    assert not missing, sorted(missing)


def test_no_scene_or_profile_comment_carries_a_measured_cost_or_result():
    """Scene files and the workflow's profiles say why a setting is what it is and point to the
    finding; a measured cost or result written beside them goes stale (issue 22 item 3): the report,
    results/<profile>/benchmarks and docs/findings/ hold those."""
    stale = re.compile(r"\bmeasured\b(?!:\s*docs/)|wall time|per simulated second|\b\d[\d,.]* (?:s|min|h) (?:a|per) (?:run|step)\b",
                       re.IGNORECASE)
    found = []
    for path in sorted((ROOT / "sph" / "scenes").glob("*.yaml")) + sorted((ROOT / "config").glob("*.yaml")):
        for number, line in enumerate(path.read_text().splitlines(), 1):
            comment = line.split("#", 1)[1] if "#" in line else ""
            if stale.search(comment):
                found.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    assert not found, found
