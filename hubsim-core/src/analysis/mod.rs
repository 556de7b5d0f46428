//! Analyses that show how faithful a mounting is: the driveline's natural modes from the
//! parameters (eigen-analysis of the linearised model) and from a run's signals.

pub mod driveline_mode;
pub mod eigen;
pub mod oscillation;
pub mod sensitivity;
