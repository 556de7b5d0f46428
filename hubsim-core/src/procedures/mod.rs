//! Set-up procedures that give the models their parameters (DOMAIN.md §5).

pub mod align;
pub mod coastdown;
pub mod coastdown_fit;
pub mod coastdown_log;
pub mod identify;
pub mod least_squares;
pub mod loadset;
