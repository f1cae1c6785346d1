"""The reproduction report (`hrc-drake reproduce`, `make reproduce`): built from shortened runs of
every registered experiment, it names every experiment, every check of every run and every
quoted claim; each quote is the paper's own text; the figures and the replay are copied next to
it; bad input exits 2."""

from __future__ import annotations

import io
import json

import pytest
import yaml

from hrc_drake.cli import main
from hrc_drake.experiments.registry import experiments
from hrc_drake.paths import REPO_DIR
from hrc_drake.report.reproduce import reproduce
from hrc_drake.report.reproduction import CLAIMS_FILE, build_report, load_claims

#: the papers' text, beside the checkout (shared/seeds); the quotes are verified where it is
SEEDS = REPO_DIR.parent / "shared" / "seeds"


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """Every experiment for 0.3 s (no figures, no replay), then the report."""
    root = tmp_path_factory.mktemp("reproduce")
    log = io.StringIO()
    records, page, md = reproduce(root / "runs", root / "report", duration=0.3, jobs=2,
                                  extra=["--no-figures", "--no-replay"], heartbeat=30.0, stream=log)
    return root, records, page, md, log.getvalue()


def test_every_experiment_runs_and_is_reported(smoke):
    root, records, page, md, log = smoke
    names = list(experiments())
    assert sorted(r.name for r in records) == sorted(names)
    assert all(r.code in (0, 1) for r in records), [(r.name, r.code) for r in records]
    assert f"{len(names)}/{len(names)}" in log and "report:" in log
    text_md, text_html = md.read_text(), page.read_text()
    for name in names:
        assert f"### {name}" in text_md and f"id='{name}'" in text_html
        summary = json.loads((root / "runs" / name / "summary.json").read_text())
        for c in summary["checks"]:
            assert f"`{c['name']}`" in text_md, (name, c["name"])
            assert f"<code>{c['name']}</code>" in text_html, (name, c["name"])


def test_every_claim_is_quoted_verbatim_and_tested_by_real_checks(smoke):
    root, _, page, md, _ = smoke
    data = yaml.safe_load(CLAIMS_FILE.read_text())
    names = set(experiments())
    assert set(data) <= names, set(data) - names
    assert names <= set(data), f"experiments without quoted claims: {names - set(data)}"
    text_md = md.read_text()
    for name, claims in load_claims().items():
        assert data[name]["paper"] == experiments()[name].paper
        summary = json.loads((root / "runs" / name / "summary.json").read_text())
        checks = {c["name"] for c in summary["checks"]}
        assert claims, name
        for c in claims:
            assert set(c.checks) <= checks, (name, set(c.checks) - checks)
            assert c.quote.replace("|", "\\|") in text_md
        # every check of the run is either tied to a claim or listed as one the paper does not
        # state (a run of 0.3 s emits the same checks as a full one: not evaluable = failed)
        covered = {n for c in claims for n in c.checks} | set(data[name].get("not_claimed_by_paper") or [])
        assert covered == checks, (name, "missing:", checks - covered, "unknown:", covered - checks)


@pytest.mark.skipif(not SEEDS.is_dir(), reason="the papers' text (shared/seeds) is not beside this checkout")
def test_every_quote_is_the_papers_own_text():
    data = yaml.safe_load(CLAIMS_FILE.read_text())
    for name, claims in load_claims().items():
        paper = " ".join((SEEDS / data[name]["paper"]).read_text().split())
        for c in claims:
            assert " ".join(c.quote.split()) in paper, (name, c.quote[:80])


def test_figures_and_replay_are_copied_next_to_the_report(tmp_path):
    runs = tmp_path / "runs"
    assert main(["run", "dc-motor-smc", "--out", str(runs / "dc-motor-smc"), "--duration", "1.0"]) in (0, 1)
    page, md = build_report(runs, tmp_path / "report")
    summary = json.loads((runs / "dc-motor-smc" / "summary.json").read_text())
    assert summary["files"]["figures"]
    for rel in summary["files"]["figures"]:
        assert (tmp_path / "report" / "dc-motor-smc" / rel).exists()
        assert f"dc-motor-smc/{rel}" in page.read_text() and f"dc-motor-smc/{rel}" in md.read_text()
    others = [n for n in experiments() if n != "dc-motor-smc"]
    assert md.read_text().count("Not run.") == len(others)


@pytest.mark.parametrize("args, needle", [
    (["reproduce", "--only", "no-such"], "--only: unknown experiment 'no-such'"),
    (["reproduce", "--jobs", "0"], "--jobs: must be >= 1"),
    (["reproduce", "--duration", "-1"], "--duration: must be > 0"),
    (["report", "--runs", "/nonexistent/runs"], "no such folder"),
])
def test_bad_input_exits_2(args, needle, tmp_path, capsys):
    assert main(args + ["--out", str(tmp_path / "r")]) == 2
    assert needle in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
