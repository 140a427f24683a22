//! Ball-race contact, eqs. (10)-(13): deflection of each ball and the forces they transmit.

use super::bearing::BearingModel;

/// One ball at one instant.
#[derive(Debug, Clone, Copy)]
pub struct BallContact {
    pub index: usize,
    /// cos phi_i, sin phi_i.
    pub cos: f64,
    pub sin: f64,
    /// delta_i of eq. (11), including clearance and defect (negative = not in contact).
    pub deflection: f64,
    /// Q_i of eq. (1); 0 when delta_i <= 0 (springs act in compression only).
    pub load: f64,
    /// The ball is inside the defect zone (eqs. 20-21).
    pub in_defect: bool,
}

/// The force of all balls on the housing (eqs. 12-13); minus this acts on the shaft.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactForce {
    pub fx: f64,
    pub fy: f64,
}

impl BearingModel {
    /// Evaluates every ball for a relative displacement (dx, dy) = shaft - housing at cage angle
    /// theta_c and shaft angle theta_s, calling `each` per ball, and returns the summed force.
    ///
    /// Trigonometry: one `sin_cos` of the cage angle per call; each ball's angle is the cage angle
    /// plus a fixed offset whose sine and cosine are precomputed (angle addition).
    #[inline(always)]
    pub fn contact_with<F: FnMut(&BallContact)>(
        &self,
        dx: f64,
        dy: f64,
        cage_angle: f64,
        shaft_angle: f64,
        mut each: F,
    ) -> ContactForce {
        let (sb, cb) = cage_angle.sin_cos();
        let has_defect = self.has_defect();
        let centre = self.defect.centre(shaft_angle);
        let mut force = ContactForce::default();
        for (index, off) in self.offsets.iter().enumerate() {
            // eq. (5): phi_i = theta_c + 2 pi (i-1)/Nb + phi_0
            let cos = cb * off.cos - sb * off.sin;
            let sin = sb * off.cos + cb * off.sin;
            let in_defect = has_defect && self.defect.contains(cage_angle + off.angle, centre);
            // eq. (11)
            let mut deflection = dx * cos + dy * sin - self.half_clearance;
            if in_defect {
                deflection -= self.defect.depth;
            }
            let load = if deflection > 0.0 {
                self.load(deflection)
            } else {
                0.0
            };
            force.fx += load * cos;
            force.fy += load * sin;
            each(&BallContact {
                index,
                cos,
                sin,
                deflection,
                load,
                in_defect,
            });
        }
        force
    }

    /// The summed force alone (the right-hand side's use).
    #[inline(always)]
    pub fn contact_force(
        &self,
        dx: f64,
        dy: f64,
        cage_angle: f64,
        shaft_angle: f64,
    ) -> ContactForce {
        self.contact_with(dx, dy, cage_angle, shaft_angle, |_| {})
    }
}
