"""The experiment framework: Experiment base (explicit CHECKS and FIGURES), the runner, the
registry of cells, the figure style. The experiments themselves live in their cell folders."""
