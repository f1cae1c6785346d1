"""Benchmark cases, one module per topic; each module has `cases(quick) -> list[BenchCase]`."""

BENCH_MODULES: list[str] = [
    "hrc_drake.benchmarks.control",
    "hrc_drake.cells.dc_motor.benchmarks",
    "hrc_drake.benchmarks.systems",
    "hrc_drake.cells.sanding.benchmarks",
    "hrc_drake.benchmarks.vision",
]
