"""Benchmark cases, one module per topic; each module has `cases(quick) -> list[BenchCase]`."""

BENCH_MODULES: list[str] = [
    "hrc_drake.benchmarks.control",
    "hrc_drake.benchmarks.dc_motor",
    "hrc_drake.benchmarks.systems",
    "hrc_drake.benchmarks.sanding",
    "hrc_drake.benchmarks.vision",
]
