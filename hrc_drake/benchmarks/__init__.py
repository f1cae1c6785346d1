"""Benchmark cases of the generic parts (control laws, systems, vision); each module has
`cases(quick) -> list[BenchCase]`. A cell's own cases come from its CellEntry.bench_cases."""
