//! The piston's secondary dynamics: its parameters and state (`piston`) and the crank-step
//! integrator (`stepper`), docs/theory.md "Equations of motion" and "Time stepping".

pub mod bore_film;
pub mod piston;
pub mod stepper;

pub use bore_film::BoreFilm;
pub use piston::{GumbelFlows, Model, PistonParams, State, StepInput, StepOutput};
pub use stepper::{LastFilm, Stepper};
