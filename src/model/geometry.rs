//! Bearing geometry and material, with validated constructors. Defaults: the 6206 of Table I.

use super::error::{check_positive, check_range, ModelError};

/// The geometry of a deep-groove ball bearing (contact angle 0). Lengths in m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Ball diameter D.
    pub ball_diameter: f64,
    /// Pitch diameter d_m.
    pub pitch_diameter: f64,
    /// Inner race groove-bottom diameter d_i.
    pub inner_diameter: f64,
    /// Outer race groove-bottom diameter d_o.
    pub outer_diameter: f64,
    /// Number of balls N_b.
    pub n_balls: usize,
    /// Inner groove curvature ratio f_i = r_groove / D (not in the paper: 0.52 typical).
    pub inner_conformity: f64,
    /// Outer groove curvature ratio f_o.
    pub outer_conformity: f64,
    /// Diametral clearance P_d (eq. 4; Table I `p_d`); negative is a preload.
    pub clearance: f64,
}

/// Lowest allowed diametral clearance: a preload deeper than this is outside the model's range
/// (the contact law and rigid-ring assumption no longer hold).
pub const MIN_CLEARANCE: f64 = -50e-6;

impl Default for Geometry {
    /// The 6206 of Table I.
    fn default() -> Self {
        Self {
            ball_diameter: 9.48e-3,
            pitch_diameter: 46.96e-3,
            inner_diameter: 37.48e-3,
            outer_diameter: 56.45e-3,
            n_balls: 9,
            inner_conformity: 0.52,
            outer_conformity: 0.52,
            clearance: 10e-6,
        }
    }
}

impl Geometry {
    /// The checks each field passes on its own (no relation between fields).
    pub fn check_fields(&self) -> Result<(), ModelError> {
        check_positive("bearing.D", self.ball_diameter)?;
        check_positive("bearing.d_m", self.pitch_diameter)?;
        check_positive("bearing.d_i", self.inner_diameter)?;
        check_positive("bearing.d_o", self.outer_diameter)?;
        if self.n_balls == 0 {
            return Err(ModelError::OutOfRange {
                field: "bearing.Nb",
                value: 0.0,
                requirement: "must be >= 1",
            });
        }
        check_range(
            "bearing.f_i",
            self.inner_conformity,
            0.5 + 1e-9,
            1.0,
            "must be in (0.5, 1]",
        )?;
        check_range(
            "bearing.f_o",
            self.outer_conformity,
            0.5 + 1e-9,
            1.0,
            "must be in (0.5, 1]",
        )?;
        check_range(
            "bearing.Pd",
            self.clearance,
            MIN_CLEARANCE,
            1e-3,
            "must be in [-50 um, 1 mm]",
        )?;
        Ok(())
    }

    /// Checks every field and their consistency; returns the geometry unchanged if valid.
    pub fn validated(self) -> Result<Self, ModelError> {
        self.check_fields()?;
        let (d, dm, di, d_o) = (
            self.ball_diameter,
            self.pitch_diameter,
            self.inner_diameter,
            self.outer_diameter,
        );
        if di >= d_o {
            return Err(ModelError::InconsistentGeometry {
                field: "bearing.d_i",
                value: di,
                expected: d_o - 2.0 * d,
                requirement: "d_i must be smaller than d_o",
            });
        }
        // The balls must fill the gap between the races: d_o - d_i = 2 D (within 1 %).
        if ((d_o - di) - 2.0 * d).abs() > 0.01 * 2.0 * d {
            return Err(ModelError::InconsistentGeometry {
                field: "bearing.d_o",
                value: d_o,
                expected: di + 2.0 * d,
                requirement: "d_o - d_i must equal 2 D within 1 %",
            });
        }
        if (dm - 0.5 * (di + d_o)).abs() > 0.01 * dm {
            return Err(ModelError::InconsistentGeometry {
                field: "bearing.d_m",
                value: dm,
                expected: 0.5 * (di + d_o),
                requirement: "d_m must equal (d_i + d_o)/2 within 1 %",
            });
        }
        // Nb balls of diameter D must fit on the pitch circle.
        let max_balls = (std::f64::consts::PI / (d / dm).asin()).floor();
        if self.n_balls as f64 > max_balls {
            return Err(ModelError::OutOfRange {
                field: "bearing.Nb",
                value: self.n_balls as f64,
                requirement: "the balls do not fit on the pitch circle",
            });
        }
        Ok(self)
    }

    /// gamma = D / d_m (contact angle 0).
    pub fn gamma(&self) -> f64 {
        self.ball_diameter / self.pitch_diameter
    }
}

/// Elastic constants of balls and races (same steel for both).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio nu.
    pub poisson_ratio: f64,
}

impl Default for Material {
    /// Bearing steel of Table I: E = 210 GPa, nu = 0.3.
    fn default() -> Self {
        Self {
            youngs_modulus: 210e9,
            poisson_ratio: 0.3,
        }
    }
}

impl Material {
    pub fn validated(self) -> Result<Self, ModelError> {
        check_positive("bearing.E", self.youngs_modulus)?;
        check_range(
            "bearing.nu",
            self.poisson_ratio,
            0.0,
            0.5 - 1e-9,
            "must be in [0, 0.5)",
        )?;
        Ok(self)
    }

    /// The plane-strain modulus E / (1 - nu^2) of eq. (2).
    pub fn reduced_modulus(&self) -> f64 {
        self.youngs_modulus / (1.0 - self.poisson_ratio * self.poisson_ratio)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(e: ModelError) -> &'static str {
        match e {
            ModelError::NotFinite { field, .. }
            | ModelError::OutOfRange { field, .. }
            | ModelError::InconsistentGeometry { field, .. } => field,
            ModelError::Ellipticity { .. } => "ellipticity",
        }
    }

    #[test]
    fn defaults_are_valid() {
        assert!(Geometry::default().validated().is_ok());
        assert!(Material::default().validated().is_ok());
    }

    #[test]
    fn each_bad_field_is_named() {
        let g = Geometry::default();
        let cases: Vec<(Geometry, &str)> = vec![
            (
                Geometry {
                    ball_diameter: -1.0,
                    ..g
                },
                "bearing.D",
            ),
            (
                Geometry {
                    ball_diameter: f64::NAN,
                    ..g
                },
                "bearing.D",
            ),
            (
                Geometry {
                    pitch_diameter: 0.0,
                    ..g
                },
                "bearing.d_m",
            ),
            (
                Geometry {
                    inner_diameter: f64::INFINITY,
                    ..g
                },
                "bearing.d_i",
            ),
            (
                Geometry {
                    outer_diameter: 60e-3,
                    ..g
                },
                "bearing.d_o",
            ),
            (
                Geometry {
                    pitch_diameter: 50e-3,
                    ..g
                },
                "bearing.d_m",
            ),
            (Geometry { n_balls: 0, ..g }, "bearing.Nb"),
            (Geometry { n_balls: 40, ..g }, "bearing.Nb"),
            (
                Geometry {
                    clearance: -51e-6,
                    ..g
                },
                "bearing.Pd",
            ),
            (
                Geometry {
                    clearance: f64::NAN,
                    ..g
                },
                "bearing.Pd",
            ),
            (
                Geometry {
                    inner_conformity: 0.5,
                    ..g
                },
                "bearing.f_i",
            ),
            (
                Geometry {
                    outer_conformity: 0.4,
                    ..g
                },
                "bearing.f_o",
            ),
        ];
        for (geom, field) in cases {
            let err = geom.validated().expect_err(field);
            assert_eq!(field_of(err.clone()), field, "{err}");
            assert!(err.to_string().contains(field));
        }
        let m = Material::default();
        assert_eq!(
            field_of(
                Material {
                    youngs_modulus: 0.0,
                    ..m
                }
                .validated()
                .unwrap_err()
            ),
            "bearing.E"
        );
        assert_eq!(
            field_of(
                Material {
                    poisson_ratio: 0.5,
                    ..m
                }
                .validated()
                .unwrap_err()
            ),
            "bearing.nu"
        );
        assert_eq!(
            field_of(
                Material {
                    poisson_ratio: f64::NAN,
                    ..m
                }
                .validated()
                .unwrap_err()
            ),
            "bearing.nu"
        );
        // A preload down to -50 um is allowed.
        assert!(Geometry {
            clearance: -50e-6,
            ..g
        }
        .validated()
        .is_ok());
    }
}
