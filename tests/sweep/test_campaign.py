"""`hrc-drake sweep` end to end on a 2-worker Dask LocalCluster (hrc_drake/sweep/campaign.py),
`run --trial SEED` (the trial from its seed alone), a crashed trial's row, --resume, Ctrl-C of
a campaign and of a run, and bad input (exit 2, nothing run). Short DC-motor trials."""

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from hrc_drake.cli import main
from hrc_drake.experiments.runner import UsageError
from hrc_drake.sweep.campaign import CampaignOptions, run_campaign
from hrc_drake.sweep.trial import run_trial

HRC = [sys.executable, "-m", "hrc_drake.cli"]
DUR = 1.0          # s per trial: the DC-motor checks are evaluable from 1 s


def _rows(path: Path) -> list[dict]:
    with (path / "trials.csv").open(newline="") as f:
        return list(csv.DictReader(f))


def test_two_workers_crash_row_and_resume(tmp_path, capsys):
    out = tmp_path / "c"
    (out / "trials").mkdir(parents=True)
    (out / "trials" / "2").write_text("a file where trial 2 writes its folder")   # trial 2 cannot write: it crashes
    opts = CampaignOptions("dc-motor-smc", trials=4, duration=DUR, workers=2, out=out)
    code, s = run_campaign(opts)
    rows = _rows(out)
    assert sorted(int(r["seed"]) for r in rows) == [0, 1, 2, 3]
    crashed = [r for r in rows if r["status"] == "crashed"]
    assert [r["seed"] for r in crashed] == ["2"] and "trials/2" in crashed[0]["error"]
    ok = [r for r in rows if r["status"] == "ok"]
    assert all(r["passed"] == "True" for r in ok) and all(r["check:one_side_error_bounded"] for r in ok)
    assert s["workers"] == 2 and len({r["worker"] for r in rows}) == 2       # both workers ran trials
    assert code == 1 and s["crashed"] == 1 and s["crashed_seeds"] == {"2": crashed[0]["error"]}
    assert (out / "figures" / "violations.png").stat().st_size > 10_000

    # an interrupted campaign: the row of seed 3 is missing; --resume runs it, and only it
    kept = [r for r in rows if r["seed"] != "3"]
    with (out / "trials.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(kept)
    code, s = run_campaign(CampaignOptions("dc-motor-smc", trials=4, duration=DUR, workers=2, out=out, resume=True))
    again = _rows(out)
    assert sorted(int(r["seed"]) for r in again) == [0, 1, 2, 3]
    assert [r for r in again if r["seed"] != "3"] == kept                 # finished rows untouched
    assert s["finished"] == 4
    with pytest.raises(UsageError, match="another campaign"):             # resume only the same campaign
        run_campaign(CampaignOptions("dc-motor-smc", trials=4, seed=1, duration=DUR, workers=2, out=out, resume=True))
    code, s = run_campaign(CampaignOptions("dc-motor-smc", trials=3, duration=DUR, workers=2, out=out, resume=True))
    assert s["finished"] == 3 and s["trials"] == 3          # ended at fewer seeds: nothing run, seeds 0-2 counted
    with pytest.raises(UsageError, match="already holds"):
        run_campaign(CampaignOptions("dc-motor-smc", trials=4, duration=DUR, workers=2, out=out))


def test_a_trial_is_reproduced_from_its_seed(tmp_path, capsys):
    row = run_trial("dc-motor-smc", 7, duration=DUR, out_root=tmp_path / "c", keep="none")
    assert row["status"] == "ok", row.get("error")
    out = tmp_path / "t7"
    assert main(["run", "dc-motor-smc", "--trial", "7", "--duration", str(DUR), "--out", str(out), "--no-figures"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["seed"] == 7 and s["trial"]["seed"] == 7
    for inv in s["trial"]["invariants"]:
        assert inv["value"] == pytest.approx(row[inv["name"]], rel=0, abs=0) and inv["passed"] == row[f"{inv['name']}:pass"]
    drawn = {k[6:]: v for k, v in row.items() if k.startswith("param:")}
    assert drawn == s["trial"]["values"]
    assert f"motor.J_m={drawn['motor.J_m']!r}" in " ".join(s["overrides"]) or any(
        o.startswith("motor.J_m=") for o in s["overrides"])


@pytest.mark.parametrize("argv, named", [
    (["sweep", "no-such-experiment", "--trials", "2"], "no-such-experiment"),
    (["sweep", "sanding-approach", "--trials", "2"], "no sweep file"),
    (["sweep", "dc-motor-smc", "--trials", "0"], "--trials"),
    (["sweep", "dc-motor-smc", "--trials", "2", "--workers", "0"], "--workers"),
    (["sweep", "dc-motor-smc", "--trials", "2", "--set", "motor.J_x=1"], "motor.J_x"),
    (["sweep", "dc-motor-smc", "--trials", "2", "--set", "motor.J_m=-1"], "motor.J_m"),
    (["sweep", "dc-motor-smc", "--trials", "2", "--scheduler", "tcp://127.0.0.1:9"], "--scheduler"),
])
def test_bad_input_exits_2_and_runs_nothing(tmp_path, capsys, argv, named):
    out = tmp_path / "bad"
    assert main(argv + ["--out", str(out)]) == 2
    assert named in capsys.readouterr().err
    assert not (out / "trials.csv").exists()


def _popen(argv: list[str]) -> subprocess.Popen:
    """The command as a person starts it in a terminal: Ctrl-C (SIGINT) interrupts it. A pytest-xdist
    worker ignores SIGINT, and an ignored signal stays ignored across exec, so restore the default."""
    return subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _wait_for(pred, timeout: float, proc: subprocess.Popen) -> None:
    t0 = time.time()
    while not pred():
        assert proc.poll() is None, proc.communicate()
        assert time.time() - t0 < timeout, "timed out"
        time.sleep(0.2)


def test_ctrl_c_keeps_the_finished_trials_and_resume_finishes(tmp_path):
    out = tmp_path / "c"
    argv = HRC + ["sweep", "dc-motor-smc", "--duration", "3", "--workers", "2", "--out", str(out)]
    # 200 trials of 3 s: far from done when Ctrl-C comes after the first row
    p = _popen(argv + ["--trials", "200"])
    _wait_for(lambda: (out / "trials.csv").exists() and len(_rows(out)) >= 1, 180, p)
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 130, stderr
    s = json.loads((out / "summary.json").read_text())
    done = len(_rows(out))
    assert s["interrupted"] and 1 <= s["finished"] == done < 200
    assert "--resume" in stdout
    # resumed, ending two seeds later: only the seeds without a row run
    p = subprocess.run(argv + ["--trials", str(done + 2), "--resume"], capture_output=True, text=True, timeout=240)
    assert p.returncode == 0, p.stderr
    assert sorted(int(r["seed"]) for r in _rows(out)) == list(range(done + 2))


def test_ctrl_c_during_a_run_writes_what_it_simulated(tmp_path):
    out = tmp_path / "r"
    p = _popen(HRC + ["run", "dc-motor-smc", "--duration", "120", "--no-figures", "--out", str(out)])
    t0 = time.time()
    while "[dc-motor-smc] t =" not in p.stderr.readline():   # the first progress line: the simulation runs
        assert p.poll() is None and time.time() - t0 < 120
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 130, stderr
    assert "Traceback" not in stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["interrupted"] is True and "Ctrl-C" in s["stopped"] and 0 < s["simulated_seconds"] < 120
    assert any(c["name"] == "run_completed" and not c["passed"] for c in s["checks"])
    sig = np.load(out / "signals.npz")
    t = sig["one_side/time"]
    assert len(t) > 10 and t[-1] == pytest.approx(s["simulated_seconds"], abs=0.01)
    assert "ended early" in stdout
