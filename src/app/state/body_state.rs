//! The Body view's state ([`crate::app::jobs::body`]): the body shown or under way, the
//! second viewing's object-colour solid around it, how it is drawn (space, turn, zoom), and the
//! metamer of the point picked inside it with its convergence.

use crate::app::jobs::job::Job;
use crate::core::metamers::body::{BodyProblem, MismatchBody};
use crate::core::solve::Solution;
use crate::core::spectra::space::ResponseSpace;
use std::sync::Arc;

/// What a body is of: settings generation, target (bit patterns) and the second viewing's name.
pub type BodyKey = (u64, Vec<u64>, String);

/// What a solid is of: settings generation and the second viewing's name.
pub type SolidKey = (u64, String);

/// What the coarse job hands on: its body, the problem, and the second viewing's space.
pub type CoarseBody = (MismatchBody, Arc<BodyProblem>, Arc<ResponseSpace>);

/// The space the body is drawn in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodySpace {
    /// The second viewing's own response space (x = R, y = G, z = B for an RGB set).
    Response,
    /// CIELAB under the second viewing, against its white (x = a*, y = L*, z = b*), through the
    /// space's map to XYZ.
    Lab,
}

/// The metamer at a point of the body: the two-viewing solve and its convergence, (step,
/// ‖residual‖) pairs ([`crate::core::metamers::two_viewings::solve_two_viewings_traced`]).
#[derive(Debug, Clone)]
pub struct PointMetamer {
    /// The solve.
    pub solution: Solution,
    /// Its convergence.
    pub trace: Vec<[f64; 2]>,
}

/// The body shown or under way, its solid, how it is drawn, and the metamer of the point picked
/// inside it.
pub struct BodyState {
    /// What the latest body (shown or under way) is of.
    pub key: Option<BodyKey>,
    /// The coarse body under way (tolerance [`crate::app::jobs::body::COARSE`]), shown first; it
    /// loads the second viewing and builds the problem, which the exact body then reuses.
    pub coarse_job: Option<Job<Result<CoarseBody, String>>>,
    /// The exact body under way (the default tolerance).
    pub job: Option<Job<Result<MismatchBody, String>>>,
    /// The latest finished body, and whether it is the coarse one.
    pub shown: Option<(Arc<MismatchBody>, bool)>,
    /// Why there is none, when the last computation failed.
    pub error: Option<String>,
    /// What the solid (shown or under way) is of.
    pub solid_key: Option<SolidKey>,
    /// The second viewing's object-colour solid under way.
    pub solid_job: Option<Job<Result<MismatchBody, String>>>,
    /// The latest finished solid (its status says when it is unbounded or empty).
    pub solid: Option<Arc<MismatchBody>>,
    /// Whether to draw the solid's outline and frame the view on it.
    pub show_solid: bool,
    /// The space drawn in.
    pub space: BodySpace,
    /// Rotation about the vertical axis and the horizontal axis, radians.
    pub yaw: f32,
    /// See `yaw`.
    pub pitch: f32,
    /// Magnification over the fitted frame (the scroll wheel).
    pub zoom: f32,
    /// The colour picked inside the body, under the second viewing (in its response space).
    pub point: Option<[f64; 3]>,
    /// Whether the current drag moves the point (it started on it) rather than turning the body.
    pub dragging_point: bool,
    /// The two-viewing solve of the point under way.
    pub metamer_job: Option<Job<Result<PointMetamer, String>>>,
    /// Its result: the spectrum that has the pick's colour and the point's.
    pub metamer: Option<Result<Arc<PointMetamer>, String>>,
    /// The second viewing the body is seen in.
    pub seen: Option<Arc<ResponseSpace>>,
    /// Where the body was last drawn on screen (for tests that click inside it).
    pub drawn_at: Option<egui::Rect>,
    /// Solve for the metamer at the centre of the body's vertices as soon as a body is shown
    /// (`--body-centre`, for screenshots and demonstrations); kept until then.
    pub centre_on_show: bool,
}

impl Default for BodyState {
    fn default() -> Self {
        Self {
            key: None,
            coarse_job: None,
            job: None,
            shown: None,
            error: None,
            solid_key: None,
            solid_job: None,
            solid: None,
            show_solid: true,
            space: BodySpace::Response,
            yaw: 0.6,
            pitch: 0.4,
            zoom: 1.0,
            point: None,
            dragging_point: false,
            metamer_job: None,
            metamer: None,
            seen: None,
            drawn_at: None,
            centre_on_show: false,
        }
    }
}

impl BodyState {
    /// Whether a body, the solid or a point's metamer is being computed.
    pub fn busy(&self) -> bool {
        self.coarse_job.is_some()
            || self.job.is_some()
            || self.metamer_job.is_some()
            || self.solid_job.is_some()
    }

    /// Stops everything under way and forgets the pick's body. A finished solid stays (it does
    /// not depend on the pick); one under way is cancelled and will be started again.
    pub fn clear(&mut self) {
        if let Some(job) = self.coarse_job.take() {
            job.cancel();
        }
        if let Some(job) = self.job.take() {
            job.cancel();
        }
        if let Some(job) = self.metamer_job.take() {
            job.cancel();
        }
        if let Some(job) = self.solid_job.take() {
            job.cancel();
            self.solid_key = None;
        }
        self.key = None;
        self.shown = None;
        self.error = None;
        self.point = None;
        self.dragging_point = false;
        self.metamer = None;
        self.seen = None;
    }
}
