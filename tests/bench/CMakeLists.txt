# Benchmarks (docs/PERFORMANCE.md): built with the project, run by hand, never by ctest.
