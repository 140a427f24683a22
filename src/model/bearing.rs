//! The validated bearing model: parameters plus everything derived from them once (K, the
//! defect depth and zone, the ball angle offsets), so the right-hand side does no set-up work.

use super::defect::{wrap_angle, Defect, DefectKind};
use super::error::ModelError;
use super::hertz::{hertz_constants, HertzConstants};
use super::kinematics::cage_ratio;
use super::limits::ContactLimits;
use super::params::BearingParams;
use std::f64::consts::TAU;

/// A bearing ready to simulate. Build it with [`BearingModel::new`], which validates everything.
#[derive(Debug, Clone, PartialEq)]
pub struct BearingModel {
    /// The parameters in use: as given, except that the geometry is resolved
    /// ([`super::Geometry::resolved`]): `d_i` and `d_o` hold the values in use, derived from
    /// `d_m`, `D` and `P_d` where they were given as 0.
    pub params: BearingParams,
    /// The Hertz procedure's intermediate results; `None` when K was given directly.
    pub hertz: Option<HertzConstants>,
    /// K in use, N/m^n.
    pub k: f64,
    pub defect: Defect,
    /// w_c / w_s of eq. (6).
    pub cage_ratio: f64,
    /// The load a ball contact can physically carry (static capacity, plausibility bound).
    pub limits: ContactLimits,
    /// P_d / 2 of eq. (4).
    pub(crate) half_clearance: f64,
    /// n == 3/2 exactly: use delta * sqrt(delta) instead of powf.
    pub(crate) three_halves: bool,
    /// For ball i: (2 pi (i-1)/Nb + phi_0, its cosine, its sine) of eq. (5).
    pub(crate) offsets: Vec<BallOffset>,
    /// The same cosines and sines as two arrays, for the right-hand side's lean loop
    /// ([`BearingModel::contact_force_masked`]).
    pub(crate) offset_cos: Vec<f64>,
    pub(crate) offset_sin: Vec<f64>,
    pub(crate) inv_shaft_mass: f64,
    pub(crate) inv_housing_mass: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BallOffset {
    pub angle: f64,
    /// `angle` wrapped to (-pi, pi], for the defect-zone test.
    pub wrapped: f64,
    pub cos: f64,
    pub sin: f64,
}

impl BearingModel {
    pub fn new(params: BearingParams) -> Result<Self, ModelError> {
        // Every field on its own first, so that an impossible value is reported as such even
        // while the geometry is (still) inconsistent; then the relations between fields.
        params.check_fields()?;
        let geometry = params.geometry.resolved()?;
        let params = BearingParams { geometry, ..params };
        let material = params.material;
        let defect = Defect::new(&params.defect, &geometry)?;
        // The contacts' Hertz geometry bounds the plausible load even where K is given directly.
        let contacts = hertz_constants(&geometry, &material)?;
        let (hertz, k) = if params.hertz_constant > 0.0 {
            (None, params.hertz_constant)
        } else {
            (Some(contacts), contacts.combined)
        };
        let limits = ContactLimits::new(&contacts, &material, k, params.exponent);
        let nb = geometry.n_balls;
        let offsets: Vec<BallOffset> = (0..nb)
            .map(|i| {
                let angle = TAU * i as f64 / nb as f64 + params.cage_phase;
                BallOffset {
                    angle,
                    wrapped: wrap_angle(angle),
                    cos: angle.cos(),
                    sin: angle.sin(),
                }
            })
            .collect();
        Ok(Self {
            params,
            hertz,
            k,
            defect,
            cage_ratio: cage_ratio(&geometry),
            limits,
            half_clearance: 0.5 * geometry.clearance,
            three_halves: params.exponent == 1.5,
            offset_cos: offsets.iter().map(|o: &BallOffset| o.cos).collect(),
            offset_sin: offsets.iter().map(|o: &BallOffset| o.sin).collect(),
            offsets,
            inv_shaft_mass: 1.0 / params.shaft.mass,
            inv_housing_mass: 1.0 / params.housing.mass,
        })
    }

    pub fn n_balls(&self) -> usize {
        self.offsets.len()
    }

    /// Hertz law of eq. (1) for a positive deflection.
    #[inline(always)]
    pub(crate) fn load(&self, delta: f64) -> f64 {
        if self.three_halves {
            self.k * delta * delta.sqrt()
        } else {
            self.k * delta.powf(self.params.exponent)
        }
    }

    /// The potential energy K delta^(n+1)/(n+1) stored in one compressed ball.
    pub(crate) fn contact_energy(&self, delta: f64) -> f64 {
        let n = self.params.exponent;
        self.k * delta.powf(n + 1.0) / (n + 1.0)
    }

    /// Does any defect exist?
    pub fn has_defect(&self) -> bool {
        self.defect.kind != DefectKind::None
    }
}
