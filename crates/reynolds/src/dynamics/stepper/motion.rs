//! The equations of motion of one crank step in the generalised coordinates `(e_t, e_b)`
//! (docs/theory.md, "Equations of motion"), and as the mass-conserving solve couples them.

use super::*;

/// The equations of motion of one step in the generalised coordinates `(e_t, e_b)`, as a
/// residual in the new velocities `v` given the film loads `[F_h, M_h, F_f, M_f]`.
pub(super) struct Motion {
    /// Mass-matrix rows acting on the accelerations `(a_t, a_b)`.
    pub(super) m1: [f64; 2],
    pub(super) m2: [f64; 2],
    pub(super) v0: [f64; 2],
    pub(super) dt: f64,
    pub(super) axial_force: f64,
    pub(super) tan_beta: f64,
    /// 1 when the film friction enters the rod force, else 0.
    pub(super) rod_friction: f64,
    /// Loads that are constants of the step (asperity contact at the held positions),
    /// `[F, M, F_f, M_f]` added to the film's.
    pub(super) extra: [f64; 4],
}

impl Motion {
    pub(super) fn new(
        pp: &PistonParams,
        model: &Model,
        st0: &State,
        s: &StepInput,
        extra: [f64; 4],
    ) -> Self {
        let l = pp.length;
        let sg = pp.cg_z / l;
        let m = pp.mass;
        let ig = pp.inertia_cg();
        let arm = pp.cg_z - pp.pin_z;
        Self {
            m1: [m * (1.0 - sg), m * sg],
            m2: [-ig / l + m * arm * (1.0 - sg), ig / l + m * arm * sg],
            v0: [st0.v_top, st0.v_bottom],
            dt: s.dt,
            axial_force: s.axial_force,
            tan_beta: s.tan_beta,
            rod_friction: if model.friction_in_rod_force {
                1.0
            } else {
                0.0
            },
            extra,
        }
    }

    /// The rod's lateral force `T_x` (N) for film friction `friction` (N); the boundary
    /// friction of the contact enters with it.
    pub(super) fn side_force(&self, friction: f64) -> f64 {
        -(self.axial_force + self.rod_friction * (friction + self.extra[2])) * self.tan_beta
    }

    /// Residual of the equations of motion for the film loads `ld` (`extra` added here).
    pub(super) fn residual(&self, v: [f64; 2], ld: [f64; 4]) -> Vector2<f64> {
        let a = [(v[0] - self.v0[0]) / self.dt, (v[1] - self.v0[1]) / self.dt];
        let x = self.extra;
        Vector2::new(
            self.m1[0] * a[0] + self.m1[1] * a[1] - self.side_force(ld[2]) - ld[0] - x[0],
            self.m2[0] * a[0] + self.m2[1] * a[1] - ld[1] - ld[3] - x[1] - x[3],
        )
    }

    /// Jacobian of the residual for load derivatives `d[j] = ∂loads/∂v_j`.
    pub(super) fn jacobian(&self, d: [[f64; 4]; 2]) -> Matrix2<f64> {
        let tb = self.rod_friction * self.tan_beta;
        Matrix2::new(
            self.m1[0] / self.dt + tb * d[0][2] - d[0][0],
            self.m1[1] / self.dt + tb * d[1][2] - d[1][0],
            self.m2[0] / self.dt - d[0][1] - d[0][3],
            self.m2[1] / self.dt - d[1][1] - d[1][3],
        )
    }
}

/// The equations of motion as the mass-conserving solve sees them.
pub(super) struct MotionCoupling<'a> {
    pub(super) motion: &'a Motion,
    pub(super) scale: [f64; 2],
}

impl Coupling for MotionCoupling<'_> {
    fn residual(&self, v: [f64; 2], loads: [f64; 4]) -> [f64; 2] {
        let r = self.motion.residual(v, loads);
        [r[0], r[1]]
    }

    fn d_velocity(&self) -> [[f64; 2]; 2] {
        let m = self.motion;
        [
            [m.m1[0] / m.dt, m.m1[1] / m.dt],
            [m.m2[0] / m.dt, m.m2[1] / m.dt],
        ]
    }

    fn d_loads(&self) -> [[f64; 4]; 2] {
        let tb = self.motion.rod_friction * self.motion.tan_beta;
        [[-1.0, 0.0, tb, 0.0], [0.0, -1.0, 0.0, -1.0]]
    }

    fn scale(&self) -> [f64; 2] {
        self.scale
    }
}
