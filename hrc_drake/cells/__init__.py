"""Builders of whole diagrams, one folder per cell (the only place that wires levels together);
cells/common/ holds what they share. Each cell folder has an entry.py registered in
hrc_drake/experiments/registry.py."""
