//! One module per subcommand.

pub mod analytic;
pub mod check;
pub mod modes;
pub mod run;
pub mod sweep;
pub mod validate;
