//! Analysis tools on top of the renderer: convergence runs against a reference (`converge`,
//! `equal_error`), the double-slit experiment of docs/PHYSICS.md §7 (`double_slit`), and the charts
//! they write (`chart`).

pub mod chart;
pub mod converge;
pub mod double_slit;
pub mod equal_error;
