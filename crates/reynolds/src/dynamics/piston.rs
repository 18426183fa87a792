//! The piston, its state, what drives a crank step and what a step records.

use crate::cavitation::Cavitation;
pub use crate::cavitation::GumbelFlows;
use crate::error::{finite, invalid, positive, Result};

/// The piston: mass, inertia, geometry, clearance and oil. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PistonParams {
    /// Piston mass `m` (kg).
    pub mass: f64,
    /// Moment of inertia about the wrist pin (kg·m²), about the axis normal to the rod plane.
    pub inertia_pin: f64,
    /// Radius `R` (m).
    pub radius: f64,
    /// Length `L` (m).
    pub length: f64,
    /// Wrist pin below the crown (m).
    pub pin_z: f64,
    /// Centre of mass below the crown (m), on the axis.
    pub cg_z: f64,
    /// Radial clearance `C` (m).
    pub clearance: f64,
    /// Oil viscosity `μ` (Pa·s).
    pub viscosity: f64,
}

impl PistonParams {
    pub fn validate(&self) -> Result<()> {
        positive("mass", self.mass)?;
        positive("inertia_pin", self.inertia_pin)?;
        positive("radius", self.radius)?;
        positive("length", self.length)?;
        positive("clearance", self.clearance)?;
        positive("viscosity", self.viscosity)?;
        for (name, z) in [("pin_z", self.pin_z), ("cg_z", self.cg_z)] {
            finite(name, z)?;
            if !(0.0..=self.length).contains(&z) {
                return Err(invalid(
                    name,
                    z,
                    &format!("must lie on the piston, in [0, {}]", self.length),
                ));
            }
        }
        if self.clearance >= self.radius {
            return Err(invalid(
                "clearance",
                self.clearance,
                &format!("must be < radius = {}", self.radius),
            ));
        }
        if self.inertia_cg() <= 0.0 {
            return Err(invalid(
                "inertia_pin",
                self.inertia_pin,
                "must exceed m·(cg_z − pin_z)² (the inertia about the centre of mass must be > 0)",
            ));
        }
        Ok(())
    }

    /// Inertia about the centre of mass, `I_g = I_pin − m (z_g − z_pin)²` (kg·m²).
    pub fn inertia_cg(&self) -> f64 {
        self.inertia_pin - self.mass * (self.cg_z - self.pin_z).powi(2)
    }
}

/// Modelling choices of the dynamics that move the headline numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub cavitation: Cavitation,
    /// Include the film friction `F_f` in the rod's side force
    /// `T_x = −(F_gas + F_f − m a) tan β` (docs/theory.md); without it `F_f` is left out.
    pub friction_in_rod_force: bool,
    /// Field of Gümbel's end flows.
    pub gumbel_flows: GumbelFlows,
    /// Boundary conditions of the mass-conserving film (`jfo`); its cavity pressure is the
    /// threshold of `gumbel`/`reynolds` too when `threshold` is `CavityPressure`.
    pub jfo: crate::cavitation::jfo::Jfo,
    /// Cavitation threshold of `gumbel` and `reynolds`.
    pub threshold: crate::cavitation::Threshold,
}

impl Model {
    /// The defaults: friction in the rod force, Gümbel flows from the linear field.
    pub fn new(cavitation: Cavitation) -> Self {
        Self {
            cavitation,
            friction_in_rod_force: true,
            gumbel_flows: GumbelFlows::Linear,
            jfo: Default::default(),
            threshold: crate::cavitation::Threshold::GasLine,
        }
    }
}

/// The piston state: positions (m) and velocities (m/s) at the crown and the skirt bottom.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    pub e_top: f64,
    pub e_bottom: f64,
    pub v_top: f64,
    pub v_bottom: f64,
}

/// What drives one crank step, all evaluated at the end of the step. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInput {
    /// Crank angle at the end of the step (rad), for reports.
    pub crank_angle: f64,
    /// Time step (s).
    pub dt: f64,
    /// Axial piston speed relative to the bore (m/s), `+z`.
    pub sliding_speed: f64,
    /// The piston's axial displacement from TDC (m, `+z`), when known: the superposed
    /// models then convert the end flows with the exact displacements over the step (the
    /// change from the last step's), else with `sliding_speed · dt`.
    pub displacement: Option<f64>,
    /// Lower end of the wetted band (m).
    pub band_end: f64,
    /// Cylinder pressure at the crown (Pa, absolute).
    pub p_top: f64,
    /// Crankcase pressure at the band's lower end (Pa, absolute).
    pub p_bottom: f64,
    /// `F_gas − m a` (N): net gas force on the piston minus its axial inertia force, `+z`.
    pub axial_force: f64,
    /// `tan β` of the rod; the rod's lateral force is `T_x = −(F_gas + F_f − m a) tan β`.
    pub tan_beta: f64,
}

/// Everything recorded at the end of one step. SI units. `StepOutput::FIELDS` names the
/// series in the order of `values()`: the schema the bindings and Python read.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutput {
    pub e_top: f64,
    pub e_bottom: f64,
    pub v_top: f64,
    pub v_bottom: f64,
    /// Film force and moment about the pin (N, N·m).
    pub force: f64,
    pub moment: f64,
    /// Friction force (N, `+z`) and its moment about the pin (N·m).
    pub friction_force: f64,
    pub friction_moment: f64,
    /// Lateral rod force on the piston `T_x` (N).
    pub side_force: f64,
    /// Asperity contact force `F_c` (N, `+x`) and moment about the pin (N·m), at the held
    /// positions of the step (zero without a contact model or with `h >= 4σ`).
    pub contact_force: f64,
    pub contact_moment: f64,
    /// Total asperity normal load `W_c = ∫∫ p_c dA` over the ring (N, `>= 0`), at the same
    /// positions: the load the asperities carry, of which `F_c` is the net lateral part.
    pub contact_normal_load: f64,
    /// Boundary friction force `F_fc` (N, `+z`) and its moment about the pin (N·m).
    pub boundary_friction: f64,
    pub boundary_friction_moment: f64,
    /// Flows relative to the bore at the crown and the band's end (m³/s, `+z`).
    pub flow_top: f64,
    pub flow_bottom: f64,
    /// Every model (`loads::EndFlows`): inflow at the crown relative to the crown and
    /// outflow at the band's end relative to that end, the oil the moving end carries
    /// included (m³/s; `jfo`: from the conservative face fluxes).
    pub inflow: f64,
    pub leakage: f64,
    /// `jfo` only (NaN otherwise): the oil in the band's interior cells after the step
    /// (m³); the step's oil balance `ΔV/Δt − inflow + leakage` (m³/s).
    pub oil_volume: f64,
    pub mass_residual: f64,
    /// `jfo`: the largest violation of the complementarity conditions the step accepted
    /// (pressure below the cavity pressure over the pressure scale, or oil above the gap
    /// over the gap); 0 when the split is exact, at most 1e-6 (`Problem::ACCEPT`,
    /// `Problem::STALL_TOLERANCE`) when it had to be accepted inexact. 0 for the other models.
    pub cavitation_violation: f64,
    /// `jfo` (NaN otherwise): the arc-weighted mean oil fraction fed at the crown and at the
    /// band's lower end in the step (`-`, in `[0, 1]`).
    pub supply_crown: f64,
    pub supply_lower: f64,
    /// `jfo` with the bore film (NaN otherwise): the oil on the bore and in the ridges
    /// ahead of the ends after the step (m³); the oil carried into the cylinder past the
    /// crown and the net oil supplied by the crankcase over the step, per second (m³/s).
    pub bore_oil: f64,
    pub cylinder_oil_flow: f64,
    pub crankcase_oil_flow: f64,
    /// Minimum film over the band at the new position (m) and where (m below the crown).
    pub min_film: f64,
    pub min_film_z: f64,
    pub cavitated_fraction: f64,
    pub newton_iterations: usize,
    pub factorizations: usize,
    /// Largest equation-of-motion residual relative to the peak load of the step.
    pub residual: f64,
}

impl StepOutput {
    /// Names of the recorded series, in the order of `values()`.
    pub const FIELDS: [&'static str; 32] = [
        "e_top",
        "e_bottom",
        "v_top",
        "v_bottom",
        "force",
        "moment",
        "friction_force",
        "friction_moment",
        "side_force",
        "contact_force",
        "contact_moment",
        "contact_normal_load",
        "boundary_friction",
        "boundary_friction_moment",
        "flow_top",
        "flow_bottom",
        "inflow",
        "leakage",
        "oil_volume",
        "mass_residual",
        "cavitation_violation",
        "supply_crown",
        "supply_lower",
        "bore_oil",
        "cylinder_oil_flow",
        "crankcase_oil_flow",
        "min_film",
        "min_film_z",
        "cavitated_fraction",
        "newton_iterations",
        "factorizations",
        "residual",
    ];

    /// The recorded values in the order of `FIELDS` (counts as `f64`).
    pub fn values(&self) -> [f64; 32] {
        [
            self.e_top,
            self.e_bottom,
            self.v_top,
            self.v_bottom,
            self.force,
            self.moment,
            self.friction_force,
            self.friction_moment,
            self.side_force,
            self.contact_force,
            self.contact_moment,
            self.contact_normal_load,
            self.boundary_friction,
            self.boundary_friction_moment,
            self.flow_top,
            self.flow_bottom,
            self.inflow,
            self.leakage,
            self.oil_volume,
            self.mass_residual,
            self.cavitation_violation,
            self.supply_crown,
            self.supply_lower,
            self.bore_oil,
            self.cylinder_oil_flow,
            self.crankcase_oil_flow,
            self.min_film,
            self.min_film_z,
            self.cavitated_fraction,
            self.newton_iterations as f64,
            self.factorizations as f64,
            self.residual,
        ]
    }
}
