//! Fracture jobs: the core's fracture and the fragments' collision shapes, computed off
//! the simulation step and swapped in a fixed number of steps after the hit.
//!
//! A job's inputs are fixed when it starts (the piece, the material, the fracture
//! options seeded by the step of the hit) and its work is a pure function of them, so
//! its result is the same on any thread and any number of threads; only the step at
//! which the result enters the world is a world decision, and it is fixed by
//! [`crate::WorldOptions::fracture_delay`]. The simulation stays deterministic.

use crate::colliders::fragment_shapes;
use crate::material::{Breakage, Material};
use rapier3d::prelude::SharedShape;
use shardkit::{FractureError, Fragment, Method};
use std::sync::Arc;
use web_time::Instant;

/// Fragments, each with its collision shapes (`None`: too thin for a hull).
pub(crate) type Broken = (Vec<Fragment>, Vec<Option<Vec<SharedShape>>>);

/// What a fracture made, before it enters the world.
pub(crate) struct Outcome {
    /// The fragments, or `None` when the piece did not break (`refused`: it failed).
    pub broken: Option<Broken>,
    /// Whether the fracture failed (counted as refused) rather than made one piece.
    pub refused: bool,
    /// Milliseconds in the core's fracture.
    pub fracture_ms: f64,
    /// Milliseconds building the shapes.
    pub shape_ms: f64,
}

/// The work of one fracture: everything it needs, owned, so that it can run on any
/// thread.
pub(crate) struct Work {
    pub piece: Arc<Fragment>,
    pub material: Arc<Material>,
    /// The core's method (`None` for a swap to fragments made ahead of time).
    pub method: Option<Method>,
    pub parallel: bool,
    /// Fragments under this volume are culled when they enter the world: they get no
    /// shapes (0 when none is culled).
    pub cull_below: f64,
}

impl Work {
    /// Breaks the piece and builds every fragment's shapes.
    pub fn run(self) -> Outcome {
        let t0 = Instant::now();
        let fragments: Result<Option<Vec<Fragment>>, ()> =
            match (&self.material.breakage, &self.method) {
                (Breakage::Prefractured(f), _) if self.piece.depth == 0 => {
                    Ok(Some(f.as_ref().clone()))
                }
                (Breakage::Prefractured(_), _) | (_, None) => Ok(None),
                (_, Some(method)) => match self.piece.fracture(method, &self.material.policy) {
                    Ok(Some(f)) if f.len() > 1 => Ok(Some(f)),
                    Ok(_) => Ok(None),
                    Err(FractureError::InvalidOptions(_))
                    | Err(FractureError::Cut(_))
                    | Err(FractureError::Voronoi(_)) => Err(()),
                },
            };
        let fracture_ms = t0.elapsed().as_secs_f64() * 1e3;
        let fragments = match fragments {
            Ok(Some(f)) => f,
            Ok(None) | Err(()) => {
                return Outcome {
                    broken: None,
                    refused: fragments.is_err(),
                    fracture_ms,
                    shape_ms: 0.0,
                }
            }
        };
        let t1 = Instant::now();
        let collider = &self.material.collider;
        let cull_below = self.cull_below;
        let shapes_of = |f: &Fragment| {
            (f.mass.volume >= cull_below)
                .then(|| fragment_shapes(f, collider))
                .flatten()
        };
        #[cfg(feature = "parallel")]
        let shapes: Vec<Option<Vec<SharedShape>>> = if self.parallel {
            use rayon::prelude::*;
            fragments.par_iter().map(shapes_of).collect()
        } else {
            fragments.iter().map(shapes_of).collect()
        };
        #[cfg(not(feature = "parallel"))]
        let shapes: Vec<Option<Vec<SharedShape>>> = {
            let _ = self.parallel;
            fragments.iter().map(shapes_of).collect()
        };
        Outcome {
            broken: Some((fragments, shapes)),
            refused: false,
            fracture_ms,
            shape_ms: t1.elapsed().as_secs_f64() * 1e3,
        }
    }
}

/// A job in flight: its result, or the slot on the worker pool it will be in.
pub(crate) enum Running {
    /// Computed already, on this thread.
    Done(Outcome),
    /// On the worker pool.
    #[cfg(feature = "parallel")]
    Pool(std::sync::Arc<Slot>),
}

/// Where a pooled job's work waits, runs and leaves its result. Whoever comes first runs
/// the work: a worker, or the step that needs the result (so a step on a busy or
/// one-thread pool never waits for a job that no thread has started).
#[cfg(feature = "parallel")]
pub(crate) struct Slot {
    state: std::sync::Mutex<State>,
    ready: std::sync::Condvar,
}

#[cfg(feature = "parallel")]
enum State {
    Queued(Work),
    Taken,
    Done(Outcome),
}

#[cfg(feature = "parallel")]
impl Slot {
    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Runs the work if nobody has taken it yet.
    fn run(&self) {
        let taken = std::mem::replace(&mut *self.lock(), State::Taken);
        let work = match taken {
            State::Queued(w) => w,
            other => {
                *self.lock() = other;
                return;
            }
        };
        let out = work.run();
        *self.lock() = State::Done(out);
        self.ready.notify_all();
    }

    /// The result, once there.
    fn wait(&self) -> Outcome {
        let mut g = self.lock();
        loop {
            if let State::Done(_) = &*g {
                if let State::Done(o) = std::mem::replace(&mut *g, State::Taken) {
                    return o;
                }
            }
            g = self.ready.wait(g).unwrap_or_else(|e| e.into_inner());
        }
    }
}

impl Running {
    /// Starts `work`: on the worker pool when `pool` and the `parallel` feature are on,
    /// here and now otherwise.
    pub fn start(work: Work, pool: bool) -> Running {
        #[cfg(feature = "parallel")]
        if pool {
            let slot = std::sync::Arc::new(Slot {
                state: std::sync::Mutex::new(State::Queued(work)),
                ready: std::sync::Condvar::new(),
            });
            let worker = slot.clone();
            rayon::spawn(move || worker.run());
            return Running::Pool(slot);
        }
        let _ = pool;
        Running::Done(work.run())
    }

    /// The result, waiting for it (or computing it here, if no worker has started it)
    /// when it is not there yet; and the milliseconds that took.
    pub fn finish(self) -> (Outcome, f64) {
        match self {
            Running::Done(o) => (o, 0.0),
            #[cfg(feature = "parallel")]
            Running::Pool(slot) => {
                let t = Instant::now();
                slot.run();
                let o = slot.wait();
                (o, t.elapsed().as_secs_f64() * 1e3)
            }
        }
    }
}
