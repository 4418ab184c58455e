//! Units at the report boundary: the one conversion table lives in
//! `bitbounce_model::display` (shared with the CLI's text and JSON).

pub use bitbounce_model::display::{display_unit, DisplayUnit, LengthScale, UnitSystem};
