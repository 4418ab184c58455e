//! The bundled font: DejaVu Sans (Bitstream Vera licence, see
//! `assets/DejaVuSans-LICENSE.txt`), registered with plotters as `sans-serif`
//! so that no system font library is needed.

use std::sync::OnceLock;

use plotters::style::{register_font, FontStyle};

use crate::PlotError;

/// DejaVu Sans, from Debian's fonts-dejavu-core.
pub(crate) static DEJAVU_SANS: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Whether the font was registered (once per process).
static REGISTERED: OnceLock<bool> = OnceLock::new();

/// The family name every text style of the figures uses.
pub(crate) const FAMILY: &str = "sans-serif";

/// Registers the bundled font with plotters; later calls are free.
pub(crate) fn register() -> Result<(), PlotError> {
    let registered = *REGISTERED.get_or_init(|| register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS).is_ok());
    if registered {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}
