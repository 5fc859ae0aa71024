//! The live convergence run: the paper's cycle stepped in the background, at a chosen speed, with
//! play, pause, single step and (by starting anew) reset.
//!
//! The worker thread owns the core [`Run`] and sends an `Update` at most about 60 times a
//! second, carrying the new trace points and the current spectrum, then asks egui to repaint.
//! While paused or finished it blocks on its control channel, so an idle run costs nothing.
//! In [`Exec::Inline`] the run is stepped on the calling thread: `Step` makes one step and
//! `Play` runs to the end, which makes tests deterministic.

use crate::app::jobs::job::Exec;
use crate::core::solve::cycle::{Run, SolverSettings, Status};
use crate::core::solve::reconstruct::{reconstruct, Setup};
use crate::core::solve::system::System;
use crate::core::solve::{Finish, Reachability};
use crate::core::spectra::space::Target;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError, Sender};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// One point of the convergence trace.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TracePoint {
    /// Step number (0 = the start, S = 0).
    pub step: usize,
    /// ‖t − achieved‖ after the step.
    pub residual: f64,
    /// Seconds of solver time since the run started (pauses excluded).
    pub elapsed_s: f64,
}

/// What the views draw: the run as last reported.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveState {
    /// The target.
    pub target: Target,
    /// The residual that counts as converged.
    pub threshold: f64,
    /// The current spectrum Sᵢ.
    pub values: Vec<f64>,
    /// The last correction: channel and k (k·Base_channel was added).
    pub correction: Option<(usize, f64)>,
    /// Every step so far.
    pub trace: Vec<TracePoint>,
    /// The current residual vector t − achieved.
    pub residual: Vec<f64>,
    /// How it ended, once it has.
    pub status: Option<Status>,
    /// Whether it is playing.
    pub playing: bool,
    /// True for a solver that is not the per-channel cycle (`newton`): it is solved in one go and
    /// only its start and end are shown.
    pub exact: bool,
    /// For an unreachable target: the nearest colour the constraint allows.
    pub nearest: Option<Nearest>,
    /// Where the final spectrum came from (the cycle, or a bounded least-squares fallback).
    pub finish: Finish,
}

impl LiveState {
    /// Steps taken so far.
    pub fn steps(&self) -> usize {
        self.trace.last().map_or(0, |p| p.step)
    }

    /// The current residual norm ‖t − C(S)‖ of the spectrum shown (once the run has ended, of
    /// the concluded spectrum, which a fallback may have replaced; the trace keeps the cycle's).
    pub fn residual_norm(&self) -> f64 {
        crate::core::spectra::space::euclidean(self.residual.iter().copied())
    }
}

/// Speed of play: steps per second, or as fast as possible.
pub const MAX_SPEED: f64 = f64::INFINITY;

enum Control {
    Play,
    Pause,
    Step,
    Speed(f64),
}

/// The reachable colour nearest an unreachable target.
#[derive(Debug, Clone, PartialEq)]
pub struct Nearest {
    /// The colour, in the response space.
    pub colour: Vec<f64>,
    /// A proven lower bound on the distance from the target to any reachable colour.
    pub distance_lower_bound: f64,
}

impl Nearest {
    /// The nearest reachable colour of a solve that ended `infeasible`; `None` for any other end.
    fn of(status: Status, reachability: Option<&Reachability>) -> Option<Self> {
        reachability
            .filter(|_| status == Status::Infeasible)
            .map(|r| Nearest {
                colour: r.nearest.clone(),
                distance_lower_bound: r.distance_lower_bound,
            })
    }
}

struct Update {
    nearest: Option<Nearest>,
    finish: Finish,
    points: Vec<TracePoint>,
    values: Vec<f64>,
    correction: Option<(usize, f64)>,
    residual: Vec<f64>,
    status: Option<Status>,
    playing: bool,
}

enum Backend {
    Inline(Box<Run<Arc<System>>>, Duration),
    Thread {
        control: Sender<Control>,
        updates: Receiver<Update>,
        stop: Arc<AtomicBool>,
    },
}

/// A live run and what it last reported.
pub struct LiveRun {
    /// What the views draw.
    pub state: LiveState,
    backend: Backend,
}

fn update_of(run: &Run<Arc<System>>, points: Vec<TracePoint>, playing: bool) -> Update {
    if run.status().is_none() {
        return Update {
            points,
            values: run.values().to_vec(),
            correction: run.last_correction(),
            residual: run.report().residual,
            status: None,
            finish: Finish::Solver,
            nearest: None,
            playing,
        };
    }
    // Ended: concluded as `Run::finish` does (the status checked against the recomputed residual
    // and the reachability; a stalled or unreachable colour finished by bounded least squares),
    // so the live view shows what every other command and view shows for this colour.
    let end = run.conclusion();
    let nearest = Nearest::of(end.status, end.reachability.as_ref());
    Update {
        points,
        residual: run
            .target()
            .0
            .iter()
            .zip(&end.achieved.0)
            .map(|(t, a)| t - a)
            .collect(),
        values: end.values,
        correction: run.last_correction(),
        status: Some(end.status),
        finish: end.finish,
        nearest,
        playing,
    }
}

fn point_of(run: &Run<Arc<System>>, clock: Duration) -> TracePoint {
    TracePoint {
        step: run.steps(),
        residual: run.report().residual_norm,
        elapsed_s: clock.as_secs_f64(),
    }
}

/// One step, with its solver time added to `clock` (so pauses and pacing are not counted).
fn timed_advance(run: &mut Run<Arc<System>>, clock: &mut Duration) -> bool {
    let t0 = Instant::now();
    let stepped = run.advance();
    *clock += t0.elapsed();
    stepped
}

impl LiveRun {
    /// Starts a run toward `target`; it plays at once at `speed` steps/s if `play`.
    pub fn start(
        system: Arc<System>,
        target: &Target,
        settings: &SolverSettings,
        exec: Exec,
        play: bool,
        speed: f64,
        ctx: &egui::Context,
    ) -> crate::core::error::Result<Self> {
        let run = Run::shared(system, target, settings)?;
        let state = LiveState {
            target: target.clone(),
            threshold: run.threshold(),
            values: run.values().to_vec(),
            correction: None,
            trace: vec![point_of(&run, Duration::ZERO)],
            residual: run.report().residual,
            status: run.status(),
            playing: play && run.status().is_none(),
            exact: false,
            nearest: None,
            finish: Finish::Solver,
        };
        let backend = match exec {
            Exec::Inline => Backend::Inline(Box::new(run), Duration::ZERO),
            Exec::Threads => {
                let (control, control_rx) = channel();
                let (update_tx, updates) = channel();
                let stop = Arc::new(AtomicBool::new(false));
                let stop2 = stop.clone();
                let ctx = ctx.clone();
                let spawned = std::thread::Builder::new()
                    .name("metamer-live-run".into())
                    .spawn(move || worker(run, control_rx, update_tx, stop2, play, speed, ctx));
                if let Err(e) = spawned {
                    eprintln!("metamer: cannot start the solver thread: {e}");
                }
                Backend::Thread {
                    control,
                    updates,
                    stop,
                }
            }
        };
        let mut live = Self { state, backend };
        if play {
            live.play();
        }
        Ok(live)
    }

    /// The pick solved in one go by a solver that is not the per-channel cycle, in the background
    /// (inline in tests); the trace is its start (S = 0) and its end.
    pub fn exact(
        setup: Arc<Setup>,
        target: &Target,
        exec: Exec,
        ctx: &egui::Context,
    ) -> crate::core::error::Result<Self> {
        target.validate()?;
        let norm = target.norm();
        let state = LiveState {
            target: target.clone(),
            threshold: setup.solver.tolerance.threshold(norm),
            values: vec![0.0; setup.settings.grid.len()],
            correction: None,
            trace: vec![TracePoint {
                step: 0,
                residual: norm,
                elapsed_s: 0.0,
            }],
            residual: target.0.clone(),
            status: None,
            playing: true,
            exact: true,
            nearest: None,
            finish: Finish::Solver,
        };
        let (control, _unused) = channel();
        let (update_tx, updates) = channel();
        let stop = Arc::new(AtomicBool::new(false));
        let target = target.clone();
        let ctx2 = ctx.clone();
        let work = move || {
            // Settings were validated when the setup was built and the target just now.
            if let Ok(s) = reconstruct(&target, &setup) {
                let residual: Vec<f64> = s
                    .target
                    .0
                    .iter()
                    .zip(&s.achieved.0)
                    .map(|(t, a)| t - a)
                    .collect();
                let nearest = Nearest::of(s.status, s.reachability.as_ref());
                let _ = update_tx.send(Update {
                    nearest,
                    points: vec![TracePoint {
                        step: s.steps,
                        residual: s.residual,
                        elapsed_s: s.elapsed.as_secs_f64(),
                    }],
                    values: s.values,
                    correction: None,
                    residual,
                    status: Some(s.status),
                    finish: s.finish,
                    playing: false,
                });
            }
            ctx2.request_repaint();
        };
        match exec {
            Exec::Inline => work(),
            Exec::Threads => {
                if let Err(e) = std::thread::Builder::new()
                    .name("metamer-exact".into())
                    .spawn(work)
                {
                    eprintln!("metamer: cannot start the solver thread: {e}");
                }
            }
        }
        let mut live = Self {
            state,
            backend: Backend::Thread {
                control,
                updates,
                stop,
            },
        };
        live.poll();
        Ok(live)
    }

    fn send(&self, c: Control) {
        if let Backend::Thread { control, .. } = &self.backend {
            let _ = control.send(c);
        }
    }

    fn apply(&mut self, u: Update) {
        self.state.trace.extend(u.points);
        self.state.values = u.values;
        self.state.correction = u.correction;
        self.state.residual = u.residual;
        self.state.status = u.status;
        self.state.nearest = u.nearest;
        self.state.finish = u.finish;
        self.state.playing = u.playing;
    }

    /// Plays to the end (inline: at once).
    pub fn play(&mut self) {
        match &mut self.backend {
            Backend::Inline(run, clock) => {
                let mut points = Vec::new();
                while timed_advance(run, clock) {
                    points.push(point_of(run, *clock));
                }
                let u = update_of(run, points, false);
                self.apply(u);
            }
            Backend::Thread { .. } => {
                self.state.playing = self.state.status.is_none();
                self.send(Control::Play);
            }
        }
    }

    /// Pauses.
    pub fn pause(&mut self) {
        self.state.playing = false;
        self.send(Control::Pause);
    }

    /// Makes one step (pausing first).
    pub fn step(&mut self) {
        match &mut self.backend {
            Backend::Inline(run, clock) => {
                let points = if timed_advance(run, clock) {
                    vec![point_of(run, *clock)]
                } else {
                    vec![]
                };
                let u = update_of(run, points, false);
                self.apply(u);
            }
            Backend::Thread { .. } => {
                self.state.playing = false;
                self.send(Control::Step);
            }
        }
    }

    /// Sets the speed of play, steps per second ([`MAX_SPEED`] for as fast as possible).
    pub fn set_speed(&mut self, speed: f64) {
        self.send(Control::Speed(speed));
    }

    /// Takes what the worker sent; true if anything changed.
    pub fn poll(&mut self) -> bool {
        let mut updates = Vec::new();
        if let Backend::Thread { updates: rx, .. } = &self.backend {
            while let Ok(u) = rx.try_recv() {
                updates.push(u);
            }
        }
        let changed = !updates.is_empty();
        for u in updates {
            self.apply(u);
        }
        changed
    }
}

impl Drop for LiveRun {
    fn drop(&mut self) {
        if let Backend::Thread { stop, .. } = &self.backend {
            stop.store(true, Ordering::Relaxed);
        }
    }
}

/// The worker: steps at `speed` while playing, blocks while paused or finished.
fn worker(
    mut run: Run<Arc<System>>,
    control: Receiver<Control>,
    updates: Sender<Update>,
    stop: Arc<AtomicBool>,
    mut playing: bool,
    mut speed: f64,
    ctx: egui::Context,
) {
    const FRAME: Duration = Duration::from_millis(16);
    let send = |run: &Run<Arc<System>>, points: Vec<TracePoint>, playing: bool| {
        let ok = updates.send(update_of(run, points, playing)).is_ok();
        ctx.request_repaint();
        ok
    };
    let mut owed = 0.0f64; // fractional steps due at a finite speed
    let mut clock = Duration::ZERO;
    loop {
        if stop.load(Ordering::Relaxed) {
            return;
        }
        let active = playing && run.status().is_none();
        let message = if active {
            let wait = if speed.is_finite() && speed < 60.0 {
                Duration::from_secs_f64(1.0 / speed.max(0.1))
            } else {
                FRAME
            };
            match control.recv_timeout(if speed.is_infinite() {
                Duration::ZERO
            } else {
                wait
            }) {
                Ok(m) => Some(m),
                Err(RecvTimeoutError::Timeout) => None,
                Err(RecvTimeoutError::Disconnected) => return,
            }
        } else {
            match control.recv() {
                Ok(m) => Some(m),
                Err(_) => return,
            }
        };
        match message {
            Some(Control::Play) => {
                playing = true;
                owed = 0.0;
                continue;
            }
            Some(Control::Pause) => {
                playing = false;
                if !send(&run, vec![], false) {
                    return;
                }
                continue;
            }
            Some(Control::Step) => {
                playing = false;
                let points = if timed_advance(&mut run, &mut clock) {
                    vec![point_of(&run, clock)]
                } else {
                    vec![]
                };
                if !send(&run, points, false) {
                    return;
                }
                continue;
            }
            Some(Control::Speed(s)) => {
                speed = s;
                continue;
            }
            None => {}
        }
        // Playing: the steps due in this slice of time.
        let mut points = Vec::new();
        if speed.is_infinite() {
            let start = Instant::now();
            while start.elapsed() < FRAME && timed_advance(&mut run, &mut clock) {
                points.push(point_of(&run, clock));
                if stop.load(Ordering::Relaxed) {
                    return;
                }
            }
        } else {
            let slice = if speed < 60.0 {
                1.0 / speed.max(0.1)
            } else {
                FRAME.as_secs_f64()
            };
            owed += speed * slice;
            while owed >= 1.0 && timed_advance(&mut run, &mut clock) {
                owed -= 1.0;
                points.push(point_of(&run, clock));
            }
        }
        let finished = run.status().is_some();
        if finished {
            playing = false;
        }
        if !send(&run, points, playing) {
            return;
        }
    }
}
