//! The energy budget of a run (`/energy`, `output.energy = true`) as a run
//! figure, `--what energy`: the energy stored in the string and its
//! springs, the rock's work and what the dashpots took, and the residual of
//! the scheme's own balance (rounding), stacked on one time axis.

/// The panels of `--what energy`: dataset, panel title, y-axis name.
pub(crate) const ENERGY_PANELS: [(&str, &str, &str); 6] = [
    ("/energy/kinetic", "kinetic energy (nodes, rig mass)", "energy"),
    ("/energy/strain", "strain energy of the string", "energy"),
    ("/energy/shock_sub", "shock-sub spring", "energy"),
    ("/energy/excitation_work", "work of the rock on the string since t = 0", "work"),
    ("/energy/dissipated_string", "dissipated by the string's dashpots since t = 0", "energy"),
    ("/energy/residual", "residual E − E0 + D − W of the scheme's balance (rounding)", "residual"),
];
