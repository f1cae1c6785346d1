"""Robustness campaigns: `hrc-drake sweep NAME --trials N` (hrc_drake/sweep/campaign.py).

A campaign runs N short trials of an experiment, each drawn from the distributions its sweep file
declares (sweeps/NAME.yaml, hrc_drake/sweep/spec.py), on Dask workers, and monitors every safety
invariant of every trial against limits fixed before the campaign (hrc_drake/sweep/invariants.py).
"""
