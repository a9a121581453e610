//! The micro-benchmarks live in `benches/` (see `benches/README.md`); this library is empty.
