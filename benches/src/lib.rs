//! Criterion benchmarks of the zupt workspace live in `benches/`; this library is empty.
