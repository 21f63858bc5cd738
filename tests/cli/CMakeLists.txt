# tests/cli: tests that run the real fieldtune executable.
