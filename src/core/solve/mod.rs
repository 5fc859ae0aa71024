//! Solving one colour: the fixed system, the paper's cycle, the exact solvers and the constraints.
//!
//! | file | what it holds |
//! |------|---------------|
//! | [`system`] | the response, basis and constraint checked once, and the reachability of a target |
//! | [`settings`] | what a run is held to: tolerance, channel order, stopping rules, the fallback |
//! | [`outcome`] | how a solve ended: status, where the spectrum came from, the solution |
//! | [`cycle`] | the paper's iterative method as a step-by-step iterator |
//! | [`lockstep`] | many colours under one system, their steps taken together |
//! | `step` | one step's arithmetic: the update, the clamp and the residual that follows them |
//! | `norm_band` | the steps whose ‖r‖² settles "go on" without its square root |
//! | [`stall`] | the cycle's stall rule, a pure function of the residuals at the sweeps' ends |
//! | [`bvls`] | bounded-variable least squares: the nearest colour a constraint can reach |
//! | [`dual_newton`] | the minimum-norm spectrum under bounds, by Newton's method on the dual |
//! | [`constraint`] | the constraints applied after each step, and their chains |
//! | [`reconstruct`](mod@reconstruct) | the dispatcher: settings → setup → the chosen solver |
//! | [`region_reach`] | reachability under a region that is not bounds alone (box + slope): a linear programme's proof |
//! | [`scale`] | targets of extreme magnitude solved in the normal range (exact power-of-two scaling) |
//! | [`record`] | the record `reconstruct` prints per colour, as a type |
//! | [`repeats`] | the distinct rows of a batch of colours: each solved once, bit-identical |
//! | [`control`] | progress and cancel for long work |

pub mod bvls;
pub mod constraint;
pub mod control;
pub mod cycle;
pub mod dual_newton;
pub mod lockstep;
mod norm_band;
pub mod outcome;
pub mod reconstruct;
pub mod record;
pub mod region_reach;
pub mod repeats;
pub mod scale;
pub mod settings;
pub mod stall;
mod step;
pub mod system;

// The group's entry points, so callers (the CLI, the tests) need not know which file holds them.
pub use constraint::Chain;
pub use control::{Cancelled, Control};
pub use cycle::{ChannelOrder, Conclusion, Finish, Solution, SolverSettings, Status, Tolerance};
pub use reconstruct::{reconstruct, reconstruct_many, GivenCurves, Settings, Setup, SolverKind};
pub use record::SolutionRecord;
pub use system::{Reachability, System};
