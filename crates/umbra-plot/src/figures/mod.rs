//! Umbra's own figures, drawn from the library's types: one run's ([`run`], with the obstacles
//! and moving nodes of [`world`], and the between-slot panels of [`between`]) and many runs'
//! ([`stats`]: `compare` and `sweep`; [`paper`]: `reproduce`).

pub mod between;
pub mod paper;
pub mod run;
pub mod stats;
pub mod world;
