//! Signal analysis for the diagnostic signatures: amplitude spectra and peak finding.

#![forbid(unsafe_code)]

pub mod spectrum;

pub use spectrum::{amplitude_spectrum, Spectrum};
