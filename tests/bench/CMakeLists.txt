# tests/bench: Google Benchmark programs (built, run by 'make bench').
