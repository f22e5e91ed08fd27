"""Support code for granet's tests and benchmarks (not part of the stable API)."""
