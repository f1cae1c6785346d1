"""The reproduction report: every paper claim beside what the simulation measured.

`build_report(runs_dir, report_dir)` reads the runs of `hrc-drake reproduce`
(runs_dir/<experiment>/summary.json, figures/, replay.html, as shared/spec/outputs.md defines
them) and writes report_dir/index.html and its Markdown twin report_dir/index.md:
- at the top, one table of every claim: experiment, where the paper states it (section,
  figure), the quote, the checks that test it and the verdict (holds: all its checks pass;
  does not hold: one fails; not checked: no check tests it; not run);
- per paper and experiment: what it does, its claims (quoted from the paper,
  hrc_drake/report/claims.yaml) each with the measured values, limits and verdicts of its checks;
  every check of the run (also those the paper does not state); the run's notes (where the
  simulation differs from the paper, and why; the README's sections give the longer account);
  its figures; a link to its replay; its simulated and wall seconds.
Figures and replays are copied next to the report, so the folder stands alone.
"""

from __future__ import annotations

import html
import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

CLAIMS_FILE = Path(__file__).with_name("claims.yaml")

HOLDS, FAILS, UNCHECKED, NOT_RUN = "holds", "does not hold", "not checked", "not run"


@dataclass
class Claim:
    """One claim of a paper, quoted (claims.yaml)."""

    quote: str
    where: str
    checks: list[str] = field(default_factory=list)


@dataclass
class ExperimentReport:
    """One experiment: its registry entry, its claims and its run (None if not run)."""

    name: str
    paper: str
    figure: str
    description: str
    claims: list[Claim]
    summary: dict[str, Any] | None

    @property
    def checks(self) -> dict[str, dict[str, Any]]:
        return {c["name"]: c for c in (self.summary or {}).get("checks", [])}

    def verdict(self, claim: Claim) -> str:
        if self.summary is None:
            return NOT_RUN
        found = [self.checks[n] for n in claim.checks if n in self.checks]
        if not found:
            return UNCHECKED
        return HOLDS if all(c["passed"] for c in found) else FAILS

    def unclaimed_checks(self) -> list[dict[str, Any]]:
        named = {n for c in self.claims for n in c.checks}
        return [c for n, c in self.checks.items() if n not in named]


def load_claims(path: Path = CLAIMS_FILE) -> dict[str, list[Claim]]:
    """{experiment: [Claim]} from claims.yaml ({} entries for experiments it does not list)."""
    if not path.exists():
        return {}
    data = yaml.safe_load(path.read_text()) or {}
    return {name: [Claim(quote=str(c["quote"]), where=str(c.get("where", "")), checks=list(c.get("checks") or []))
                   for c in (entry or {}).get("claims", [])]
            for name, entry in data.items()}


def collect(runs_dir: Path, claims: dict[str, list[Claim]] | None = None) -> list[ExperimentReport]:
    """Every registered experiment with its claims and its run in runs_dir (registry order)."""
    from hrc_drake.experiments.registry import experiments

    claims = load_claims() if claims is None else claims
    out = []
    for name, exp in experiments().items():
        f = Path(runs_dir) / name / "summary.json"
        summary = json.loads(f.read_text()) if f.exists() else None
        out.append(ExperimentReport(name=name, paper=exp.paper, figure=exp.figure, description=exp.summary,
                                    claims=claims.get(name, []), summary=summary))
    return out


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _copy_outputs(rep: ExperimentReport, runs_dir: Path, report_dir: Path) -> tuple[list[str], str | None]:
    """Copies the run's figures and replay next to the report; returns their relative paths."""
    if rep.summary is None:
        return [], None
    src, dst = Path(runs_dir) / rep.name, Path(report_dir) / rep.name
    figs = []
    for rel in rep.summary.get("files", {}).get("figures", []):
        if (src / rel).exists():
            (dst / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src / rel, dst / rel)
            figs.append(f"{rep.name}/{rel}")
    replay = rep.summary.get("files", {}).get("replay")
    if replay and (src / replay).exists():
        dst.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src / replay, dst / replay)
        replay = f"{rep.name}/{replay}"
    else:
        replay = None
    return figs, replay


def _claim_rows(rep: ExperimentReport) -> list[tuple[Claim, str, list[dict[str, Any]], list[str]]]:
    rows = []
    for c in rep.claims:
        found = [rep.checks[n] for n in c.checks if n in rep.checks]
        missing = [n for n in c.checks if n not in rep.checks]
        rows.append((c, rep.verdict(c), found, missing))
    return rows


INTRO = ("Every claim of the three papers this project simulates, quoted, beside what the simulation "
         "measured (`make reproduce`: every experiment at full length). A claim holds when every check "
         "that tests it passes. Each check's limit is fixed before the run, from the paper's numbers "
         "or the parameters.")


def _totals_line(reports: list[ExperimentReport]) -> str:
    """The claims by verdict and the checks passed, in one sentence."""
    t = {HOLDS: 0, FAILS: 0, UNCHECKED: 0, NOT_RUN: 0}
    for r in reports:
        for c in r.claims:
            t[r.verdict(c)] += 1
    runs = [r for r in reports if r.summary is not None]
    n_checks = sum(len(r.checks) for r in runs)
    n_pass = sum(sum(c["passed"] for c in r.checks.values()) for r in runs)
    return (f"Claims: {t[HOLDS]} hold, {t[FAILS]} do not hold, {t[UNCHECKED]} not checked, {t[NOT_RUN]} not run. "
            f"Checks: {n_pass} of {n_checks} pass over {len(runs)} of {len(reports)} experiments.")


# ------------------------------------------------------------------------------------ Markdown
def _md_check(k: dict[str, Any]) -> str:
    return (f"- `{k['name']}` = {_fmt(k['value'])} (limit {k['limit']}): "
            f"{'pass' if k['passed'] else 'FAIL'}. {k.get('description', '')}")


def _md(reports: list[ExperimentReport], outputs: dict[str, tuple[list[str], str | None]]) -> str:
    L = ["# Reproduction report", "", INTRO, "", _totals_line(reports), ""]
    L += ["| experiment | where | claim | checks | verdict |", "|---|---|---|---|---|"]
    for r in reports:
        for c, verdict, found, _ in _claim_rows(r):
            q = c.quote.replace("|", "\\|")
            L.append(f"| [{r.name}](#{r.name}) | {c.where} | “{q}” | {', '.join(c.checks) or '-'} | **{verdict}** |")
        if not r.claims:
            L.append(f"| [{r.name}](#{r.name}) | {r.figure} | (no claim quoted) | - | - |")
    for paper in dict.fromkeys(r.paper for r in reports):
        L += ["", f"## {paper}", ""]
        for r in (x for x in reports if x.paper == paper):
            L += [f"### {r.name}", "", f"{r.figure}: {r.description}", ""]
            if r.summary is None:
                L += ["Not run.", ""]
                continue
            s = r.summary
            L += [f"{s['simulated_seconds']:.1f} s simulated in {s['wall_seconds']:.0f} s "
                  f"({'all checks pass' if s['passed'] else 'a check fails'}).", ""]
            for c, verdict, found, missing in _claim_rows(r):
                L += [f"> “{c.quote}” ({c.where})", "", f"**{verdict}**" + (":" if found else "")]
                L += [_md_check(k) for k in found]
                for n in missing:
                    L.append(f"- `{n}`: not in this run's checks")
                L.append("")
            extra = r.unclaimed_checks()
            if extra:
                L += ["Checks the paper does not state:", ""]
                L += [_md_check(k) for k in extra]
                L.append("")
            if s.get("notes"):
                L += ["Where the simulation differs, and notes of the run:", ""]
                L += [f"- {n}" for n in s["notes"]] + [""]
            figs, replay = outputs.get(r.name, ([], None))
            L += [f"![{Path(f).name}]({f})" for f in figs]
            if replay:
                L += ["", f"[replay]({replay})"]
            L.append("")
    return "\n".join(L) + "\n"


# ---------------------------------------------------------------------------------------- HTML
_CSS = """body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;width:100%;margin:1em 0}td,th{border:1px solid #ccc;padding:4px 6px;
vertical-align:top;font-size:0.9em}th{background:#f3f3f3}blockquote{border-left:4px solid #99c;margin:0.5em 0;
padding:0.2em 1em;background:#f7f7fc}.holds{color:#070;font-weight:bold}.fails{color:#b00;font-weight:bold}
.unchecked,.notrun{color:#777;font-weight:bold}img{max-width:100%;border:1px solid #ddd;margin:0.3em 0}
code{background:#f3f3f3;padding:0 2px}"""
_CLASS = {HOLDS: "holds", FAILS: "fails", UNCHECKED: "unchecked", NOT_RUN: "notrun"}


def _e(x: Any) -> str:
    return html.escape(str(x))


def _html(reports: list[ExperimentReport], outputs: dict[str, tuple[list[str], str | None]]) -> str:
    H = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>Reproduction report</title>",
         f"<style>{_CSS}</style></head><body><h1>Reproduction report</h1>",
         f"<p>{_e(INTRO)}</p>", f"<p>{_e(_totals_line(reports))}</p>"]
    H.append("<table><tr><th>experiment</th><th>where</th><th>claim</th><th>checks</th><th>verdict</th></tr>")
    for r in reports:
        for c, verdict, _, _ in _claim_rows(r):
            H.append(f"<tr><td><a href='#{_e(r.name)}'>{_e(r.name)}</a></td><td>{_e(c.where)}</td>"
                     f"<td>“{_e(c.quote)}”</td><td>{_e(', '.join(c.checks) or '-')}</td>"
                     f"<td class='{_CLASS[verdict]}'>{_e(verdict)}</td></tr>")
        if not r.claims:
            H.append(f"<tr><td><a href='#{_e(r.name)}'>{_e(r.name)}</a></td><td>{_e(r.figure)}</td>"
                     "<td>(no claim quoted)</td><td>-</td><td>-</td></tr>")
    H.append("</table>")

    def check_table(rows: list[dict[str, Any]]) -> str:
        out = ["<table><tr><th>check</th><th>measured</th><th>limit</th><th>verdict</th><th>what it asserts</th></tr>"]
        for k in rows:
            out.append(f"<tr><td><code>{_e(k['name'])}</code></td><td>{_e(_fmt(k['value']))}</td>"
                       f"<td>{_e(k['limit'])}</td><td class='{'holds' if k['passed'] else 'fails'}'>"
                       f"{'pass' if k['passed'] else 'FAIL'}</td><td>{_e(k.get('description', ''))}</td></tr>")
        out.append("</table>")
        return "".join(out)

    for paper in dict.fromkeys(r.paper for r in reports):
        H.append(f"<h2>{_e(paper)}</h2>")
        for r in (x for x in reports if x.paper == paper):
            H.append(f"<h3 id='{_e(r.name)}'>{_e(r.name)}</h3><p>{_e(r.figure)}: {_e(r.description)}</p>")
            if r.summary is None:
                H.append("<p class='notrun'>Not run.</p>")
                continue
            s = r.summary
            H.append(f"<p>{s['simulated_seconds']:.1f} s simulated in {s['wall_seconds']:.0f} s "
                     f"({'all checks pass' if s['passed'] else 'a check fails'}).</p>")
            for c, verdict, found, missing in _claim_rows(r):
                H.append(f"<blockquote>“{_e(c.quote)}” ({_e(c.where)})</blockquote>"
                         f"<p class='{_CLASS[verdict]}'>{_e(verdict)}</p>")
                if found:
                    H.append(check_table(found))
                for n in missing:
                    H.append(f"<p><code>{_e(n)}</code>: not in this run's checks</p>")
            extra = r.unclaimed_checks()
            if extra:
                H.append("<p>Checks the paper does not state:</p>" + check_table(extra))
            if s.get("notes"):
                H.append("<p>Where the simulation differs, and notes of the run:</p><ul>"
                         + "".join(f"<li>{_e(n)}</li>" for n in s["notes"]) + "</ul>")
            figs, replay = outputs.get(r.name, ([], None))
            H += [f"<div><img src='{_e(f)}' alt='{_e(Path(f).name)}'></div>" for f in figs]
            if replay:
                H.append(f"<p><a href='{_e(replay)}'>replay (Meshcat)</a></p>")
    H.append("</body></html>")
    return "\n".join(H)


def build_report(runs_dir: Path, report_dir: Path, claims: dict[str, list[Claim]] | None = None
                 ) -> tuple[Path, Path]:
    """Writes report_dir/index.html and index.md from the runs in runs_dir (module docstring)."""
    report_dir = Path(report_dir)
    report_dir.mkdir(parents=True, exist_ok=True)
    reports = collect(Path(runs_dir), claims)
    outputs = {r.name: _copy_outputs(r, Path(runs_dir), report_dir) for r in reports}
    md, page = report_dir / "index.md", report_dir / "index.html"
    md.write_text(_md(reports, outputs))
    page.write_text(_html(reports, outputs))
    return page, md
