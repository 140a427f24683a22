//! Signal analysis for the diagnostic signatures: amplitude spectra and peak finding.

pub mod spectrum;

pub use spectrum::{amplitude_spectrum, Spectrum};
