//! The numerical sintering that builds the wheel body.

use serde::{Deserialize, Serialize};

use crate::error::Bound::*;

parameter_group! {
    /// Numerical sintering (paper Section 3.1, ref. [21]): dense random packing, bonding, shrink.
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct PackingParameters in (ModelParameters.packing) {
        /// Seed of the random wheel (packing, bond-fracture release, fracture term). Default 1.
        pub seed: u64 = 1
            => SEED "seed",
            fmi Integer 1020 "seed": "seed of the random wheels (packing, bond-fracture release, fracture term)";
        /// Where packed and built wheels are cached on disk (`cache`, `packing::cache`,
        /// `pipeline::model_cache`; a re-instantiation of the same wheels reads them instead of
        /// building them): empty for the default (`$GRINDING_CONTACT_CACHE`, else
        /// `$XDG_CACHE_HOME/grinding-contact/packings`, else `~/.cache/grinding-contact/packings`),
        /// `off` for none, or an absolute directory. It changes how fast a wheel is built, never
        /// the wheel. Default empty.
        #[serde(default)]
        pub cache: String = String::new()
            => PACKING_CACHE "packing_cache",
            fmi String 1023 "packingCache":
                "where packed and built wheels are cached on disk (a re-instantiation of the same wheels reads them instead of building them): empty for $GRINDING_CONTACT_CACHE or else $XDG_CACHE_HOME/grinding-contact/packings (~/.cache/...), off for none, or an absolute directory; it changes the build time, never the wheel";
        /// Radial margin packed beyond d_s/2 and above the cutting plane, in mean grain
        /// diameters, cut away afterwards so that no wall effect reaches the model [-]. Default 1.5.
        pub margin_in_grains: f64 = 1.5
            => PACKING_MARGIN "packing_margin_in_grains", range Inclusive(0.5), Inclusive(5.0),
            fmi Real 1021 "packingMargin": "radial margin packed beyond the model and cut away, in mean grain diameters";
        /// Two elements of the dense packing are bonded when their gap is below this fraction of
        /// the sum of their radii [-]. Default 0.01.
        pub bond_tolerance: f64 = 0.01
            => BOND_TOLERANCE "bond_tolerance", range Inclusive(0.0), Inclusive(0.2),
            fmi Real 1022 "bondTolerance":
                "two elements are bonded when their gap is below this fraction of the sum of their radii";
    }
}
