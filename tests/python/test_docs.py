"""The documentation says what is true and stays a user's guide.

- README.md is at most README_LINES lines.
- Every fenced block whose info string is `sh runnable` (a fence line of exactly "```sh runnable")
  in README.md or docs/*.md runs as written: `bash -euo pipefail -c BLOCK` from the repository
  root must exit 0 within RUNNABLE_SECONDS. Blocks that take long (the test suite, a render, the
  package) are fenced as plain `sh` and only shown.
- Every relative link in README.md, docs/*.md, CHANGELOG.md and training/README.md points at a file
  that exists, and a link with an anchor (`FILE.md#anchor`, `#anchor`) at a heading of that file,
  by GitHub's rule for heading anchors. The class reference's tutorial links into this repository
  (https://github.com/cadenza-godot/cadenza/blob/main/PATH#anchor) must resolve the same way, and
  every class has at least one.
- The rule for measurements, in docs/BENCHMARKS.md, docs/EVALUATION.md and docs/RELIABILITY.md:
  each has at least one table, and every table (a line starting with `|` followed by a delimiter
  line of `|`, `-`, `:` and spaces) has, between the nearest heading above it and the table, a
  fenced `sh` block (runnable or not) that is not empty: the command that makes the table.
- No history in the README or docs/: no commit hash (a word of 7 to 40 lowercase hex digits, at
  least one of them a digit, so English words like "defaced" pass) and no date (YYYY-MM-DD) outside
  fenced blocks.
- CHANGELOG.md has an `## [Unreleased]` section and an `## [VERSION] - YYYY-MM-DD` entry for
  plugin.cfg's version; the release workflow runs `tools/cadenza package` (the command the test
  suite runs) and its tag check accepts `vVERSION` and refuses any other tag.
"""

import configparser
import os
import re
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
README = REPO / "README.md"
DOCS = sorted((REPO / "docs").glob("*.md"))
MEASURED = [REPO / "docs" / name for name in ("BENCHMARKS.md", "EVALUATION.md", "RELIABILITY.md")]
LINKED = [README, *DOCS, REPO / "CHANGELOG.md", REPO / "training" / "README.md"]
WORKFLOW = REPO / ".github" / "workflows" / "release.yml"
PUBLIC = "https://github.com/cadenza-godot/cadenza/blob/main/"
README_LINES = 250
RUNNABLE_SECONDS = 300

FENCE = re.compile(r"^(\s*)(```+|~~~+)\s*(.*?)\s*$")
HEADING = re.compile(r"^#{1,6}\s+(.*?)\s*#*\s*$")
TABLE_DELIMITER = re.compile(r"^\s*\|?[\s:|-]*-[\s:|-]*$")
LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
COMMIT = re.compile(r"\b(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}\b")
DATE = re.compile(r"\b20\d\d-\d\d-\d\d\b")


def plugin_version():
    config = configparser.ConfigParser()
    config.read(REPO / "godot_project" / "addons" / "cadenza" / "plugin.cfg")
    return config.get("plugin", "version").strip('"')


def parse(path):
    """(blocks, prose) of a markdown file: blocks as (first line number, info string, body), prose as
    (line number, text) for every line outside fenced blocks."""
    blocks, prose, fence = [], [], None
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        found = FENCE.match(line)
        if fence is None:
            if found:
                fence = (found[2], number, found[3], [])
            else:
                prose.append((number, line))
        elif found and found[2].startswith(fence[0]) and not found[3]:
            blocks.append((fence[1], fence[2], "\n".join(fence[3])))
            fence = None
        else:
            fence[3].append(line)
    assert fence is None, f"{path.name}:{fence[1]}: a fenced block is never closed"
    return blocks, prose


def without_code_spans(text):
    return re.sub(r"`[^`]*`", "", text)


def anchor(heading):
    """GitHub's anchor for a heading: the rendered text lowercased, everything but letters, digits,
    spaces, hyphens and underscores dropped, spaces made hyphens."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)
    text = re.sub(r"[^\w\- ]", "", text.lower())
    return text.replace(" ", "-")


def anchors(path):
    seen, result = {}, set()
    for _, line in parse(path)[1]:
        found = HEADING.match(line)
        if found:
            base = anchor(found[1])
            count = seen.get(base, 0)
            seen[base] = count + 1
            result.add(base if count == 0 else f"{base}-{count}")
    return result


def runnable_blocks():
    return [(path, line, body) for path in (README, *DOCS) for line, info, body in parse(path)[0]
            if info == "sh runnable"]


def relative(path):
    return path.relative_to(REPO).as_posix()


def test_the_readme_stays_within_its_line_budget():
    lines = len(README.read_text(encoding="utf-8").splitlines())
    assert lines <= README_LINES, f"README.md has {lines} lines, more than {README_LINES}: move detail to docs/"


def test_the_readme_and_docs_have_runnable_commands():
    assert any(path == README for path, _, _ in runnable_blocks()), "README.md has no ```sh runnable block"
    assert any(path != README for path, _, _ in runnable_blocks()), "docs/ has no ```sh runnable block"


@pytest.mark.parametrize("path, line, body", runnable_blocks(),
                         ids=[f"{relative(p)}:{n}" for p, n, _ in runnable_blocks()])
def test_a_runnable_block_runs_as_written(path, line, body):
    assert body.strip(), f"{relative(path)}:{line}: an empty runnable block"
    try:
        result = subprocess.run(["bash", "-euo", "pipefail", "-c", body], cwd=REPO, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True, timeout=RUNNABLE_SECONDS)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{relative(path)}:{line}: did not finish in {RUNNABLE_SECONDS} s; fence it as plain sh:\n{body}")
    assert result.returncode == 0, f"{relative(path)}:{line} exited {result.returncode}:\n{body}\n---\n{result.stdout}"


def link_problem(source, target):
    """Why `target`, linked from `source`, does not resolve; None when it does."""
    target, _, fragment = target.partition("#")
    file = (source.parent / target).resolve() if target else source
    if not file.exists():
        return f"{target} does not exist"
    if fragment and file.suffix == ".md" and fragment not in anchors(file):
        return f"{relative(file)} has no heading for #{fragment}"
    return None


@pytest.mark.parametrize("path", LINKED, ids=relative)
def test_every_relative_link_resolves(path):
    problems = []
    for number, line in parse(path)[1]:
        for target in LINK.findall(without_code_spans(line)):
            if re.match(r"[a-z][a-z0-9+.-]*:", target):  # https:, mailto:, ...
                continue
            problem = link_problem(path, target)
            if problem:
                problems.append(f"{relative(path)}:{number}: ({target}) {problem}")
    assert not problems, "\n".join(problems)


def test_the_class_reference_links_to_sections_that_exist():
    problems = []
    for xml in sorted((REPO / "gdextension" / "doc_classes").glob("*.xml")):
        links = [link.text.strip() for link in ET.parse(xml).getroot().iter("link")]
        if not links:
            problems.append(f"{xml.name}: no <link> in <tutorials>")
        for url in links:
            if url.startswith(PUBLIC):
                problem = link_problem(REPO / "README.md", url[len(PUBLIC):])
                if problem:
                    problems.append(f"{xml.name}: {url}: {problem}")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", MEASURED, ids=relative)
def test_every_measured_table_has_its_command_above_it(path):
    blocks, prose = parse(path)
    lines = dict(prose)
    section_start, tables, problems = 0, 0, []
    for number, line in prose:
        if HEADING.match(line):
            section_start = number
        elif (line.lstrip().startswith("|") and number + 1 in lines and TABLE_DELIMITER.match(lines[number + 1])
              and not (number - 1 in lines and lines[number - 1].lstrip().startswith("|"))):
            tables += 1
            commands = [b for b in blocks if section_start < b[0] < number and b[1].split()[:1] == ["sh"]
                        and b[2].strip()]
            if not commands:
                problems.append(f"{relative(path)}:{number}: a table with no ```sh block above it in its section")
    assert tables, f"{relative(path)} has no table"
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", [README, *DOCS], ids=relative)
def test_no_measurement_history(path):
    problems = [f"{relative(path)}:{number}: {match}" for number, line in parse(path)[1]
                for match in COMMIT.findall(line) + DATE.findall(line)]
    assert not problems, "commit hashes or dates (history belongs in CHANGELOG.md):\n" + "\n".join(problems)


def test_the_changelog_has_the_plugin_version():
    text = (REPO / "CHANGELOG.md").read_text(encoding="utf-8")
    assert re.search(r"^## \[Unreleased\]$", text, re.M), "CHANGELOG.md: no ## [Unreleased] section"
    version = plugin_version()
    assert re.search(rf"^## \[{re.escape(version)}\] - \d{{4}}-\d\d-\d\d$", text, re.M), (
        f"CHANGELOG.md: no '## [{version}] - YYYY-MM-DD' entry for plugin.cfg's version")


def workflow_step(name):
    """The `run:` script of the release workflow's step called `name`."""
    lines = WORKFLOW.read_text(encoding="utf-8").splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip() == f"- name: {name}")
    run = next(i for i in range(start + 1, len(lines)) if lines[i].strip().startswith("run:"))
    indent = len(lines[run]) - len(lines[run].lstrip())
    if lines[run].strip() != "run: |":
        return lines[run].strip()[len("run:"):].strip()
    body = []
    for line in lines[run + 1:]:
        if line.strip() and len(line) - len(line.lstrip()) <= indent:
            break
        body.append(line)
    return "\n".join(body)


def test_the_release_workflow_packages_with_the_tested_command():
    assert "tools/cadenza package" in workflow_step("Build and check the package")
    assert "tools/package.py" in (REPO / "tools" / "run_tests.py").read_text(), (
        "tools/cadenza test no longer runs the package the release workflow publishes")


@pytest.mark.parametrize("tag, accepted", [("v{version}", True), ("v{version}.9", False), ("{version}", False)])
def test_the_release_workflow_checks_the_tag(tmp_path, tag, accepted):
    tag = tag.format(version=plugin_version())
    env = dict(os.environ, GITHUB_REF_NAME=tag, RUNNER_TEMP=str(tmp_path), GITHUB_ENV=str(tmp_path / "env"))
    result = subprocess.run(["bash", "-c", workflow_step("Check the tag against plugin.cfg and CHANGELOG.md")],
                            cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert (result.returncode == 0) == accepted, f"tag {tag}: exit {result.returncode}\n{result.stdout}"
    if accepted:
        assert (tmp_path / "env").read_text() == f"VERSION={plugin_version()}\n"
        notes = (tmp_path / "notes.md").read_text()
        assert "### Added" in notes and "## [" not in notes, notes


def test_ci_runs_the_commands_the_readme_gives():
    # CI must run what the README tells users: the developers' test command and the demo's
    # self-test as a musician runs it. A README command CI does not run can break unseen.
    ci = (REPO / ".ci" / "run").read_text()
    readme = README.read_text(encoding="utf-8")
    for command in ("tools/cadenza test", "./cadenza-demo.x86_64 --headless -- --self-test"):
        assert command in readme, command
        assert command in ci, f".ci/run does not run the README's {command!r}"
