//! `reynolds`: the numerical kernel of pistondyn.
//!
//! Film geometry of a ringless piston in its bore, the finite-volume Reynolds equation, its
//! solvers, cavitation, the load, friction and flow integrals, and the secondary-dynamics
//! stepper. No Python here: the bindings (`pistondyn-py`) convert and delegate. All
//! quantities are SI; conventions are those of the project's `docs/theory.md`: `z` from the
//! crown toward the skirt, `+x` (θ = 0) the thrust side, `h = C − e(z) cos θ`.
//!
//! ```no_run
//! use reynolds::{Cavitation, FilmInput, FilmSolver, Grid, Method};
//!
//! let mut solver = FilmSolver::new(Grid::new(48, 16)?, Cavitation::Reynolds, Method::Auto)?;
//! let film = FilmInput {
//!     radius: 11.5e-3, clearance: 4e-6, viscosity: 5e-3, piston_length: 22e-3,
//!     band_end: 22e-3, pin_z: 11e-3, e_top: 1e-6, e_bottom: -1e-6, de_top: 0.0,
//!     de_bottom: 0.0, sliding_speed: -2.8, p_top: 6e5, p_bottom: 1.148e5,
//!     profile: Default::default(),
//! };
//! let sol = solver.solve(&film)?;
//! println!("F_h = {} N, M_h = {} N·m", sol.loads.force, sol.loads.moment);
//! # Ok::<(), reynolds::Error>(())
//! ```
//!
//! Modules: `grid` (the node grid, half-ring symmetry), `film` (one instant's inputs),
//! `assemble` (the 5-point stencil), `solve` (sparse, band, SOR, active set), `cavitation`
//! (gas line, Gümbel clamp, Swift–Stieber held set), `contact` (asperities), `loads` (integrals as weights),
//! `film_solver` (the film at one instant), `dynamics` (piston, stepper).
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used))]

pub mod assemble;
pub mod bore;
pub mod cavitation;
pub mod contact;
pub mod dynamics;
pub mod error;
pub mod film;
pub mod film_solver;
pub mod grid;
pub mod loads;
pub mod solve;
pub mod supply;

pub use bore::Bore;
pub use cavitation::Cavitation;
pub use contact::{Asperity, ContactLoads};
pub use dynamics::{
    BoreFilm, GumbelFlows, LastFilm, Model, PistonParams, State, StepInput, StepOutput, Stepper,
};
pub use error::{Error, Result, Value};
pub use film::{FilmInput, Profile};
pub use film_solver::{FilmSolution, FilmSolver};
pub use grid::Grid;
pub use loads::Loads;
pub use solve::{LinearParts, Method, SorOptions, SorStats};
pub use supply::{EndFill, EndSupply};
