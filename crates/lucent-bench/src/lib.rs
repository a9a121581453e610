//! The micro-benchmarks live in `benches/` (see `benches/README.md`), `lucent-rays` in
//! `src/bin/` (see `bench/embree/README.md`); this library is empty.
