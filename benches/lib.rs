//! What the benchmark report (`report/`) and the criterion benches share beyond the examples'
//! code (`caustics-examples`): the crate's hierarchies against obvhs's on the same scenes and
//! rays ([`kernels`]).

pub mod kernels;
