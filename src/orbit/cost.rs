//! Where the solver's CPU time goes, stage by stage, on this thread (a profile for the
//! diagnostics in examples/; on wasm32, which has no clock, nothing is measured).
//!
//! Each stage's time is exclusive: a stage entered within another pauses it, so that the
//! totals add up to the time spent in all stages. A stage that
//! absorbs what it calls keeps it (the contact-limit search's
//! own collocation solves are the search's cost).

/// A stage of the solver whose time is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// Fourier collocation of the orbit in contact: the harmonic ladder, the continuation
    /// in eta and Newton's residuals (its linear algebra apart: [`Stage::DenseLu`]).
    Collocation,
    /// Fourier collocation allowing contact loss (the hybrid model's start).
    CollocationAllowingContactLoss,
    /// Dense LU factorisations and solves of Newton's matrix in the collocation.
    DenseLu,
    /// RK4 shooting continued in eta where collocation did not converge.
    ShootingFallback,
    /// The hybrid model's transient integration before Newton's method.
    HybridTransient,
    /// Newton's method on the hybrid model's stroboscopic map (with the variational
    /// equations) and the least-period checks.
    HybridNewton,
    /// The long-time mean of an irregular motion.
    HybridLongTimeMean,
    /// The largest eta that keeps contact (bracketed search).
    ContactLimit,
}

impl Stage {
    /// Every stage, in the order the profile prints them.
    pub const ALL: [Stage; 8] = [
        Stage::Collocation,
        Stage::DenseLu,
        Stage::CollocationAllowingContactLoss,
        Stage::ShootingFallback,
        Stage::HybridTransient,
        Stage::HybridNewton,
        Stage::HybridLongTimeMean,
        Stage::ContactLimit,
    ];

    /// The stage's name as the profile prints it.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Collocation => "collocation (ladder, continuation, residuals)",
            Stage::DenseLu => "collocation: dense LU of Newton's matrix",
            Stage::CollocationAllowingContactLoss => "collocation allowing contact loss",
            Stage::ShootingFallback => "shooting fallback",
            Stage::HybridTransient => "hybrid transient",
            Stage::HybridNewton => "hybrid Newton (stroboscopic map)",
            Stage::HybridLongTimeMean => "hybrid long-time mean",
            Stage::ContactLimit => "contact limit",
        }
    }

    /// Whether the stages entered within this one count as this one.
    #[cfg_attr(target_arch = "wasm32", allow(dead_code))]
    fn absorbs_nested(self) -> bool {
        self == Stage::ContactLimit
    }

    fn index(self) -> usize {
        Stage::ALL.iter().position(|&s| s == self).unwrap_or(0)
    }
}

/// CPU seconds and entries of each stage, indexed as [`Stage::ALL`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    /// Seconds spent in each stage (exclusive).
    pub seconds: [f64; 8],
    /// Times each stage was entered.
    pub entries: [usize; 8],
}

impl StageTimes {
    /// The seconds of `stage`.
    pub fn of(&self, stage: Stage) -> f64 {
        self.seconds[stage.index()]
    }

    /// The seconds of all stages.
    pub fn total(&self) -> f64 {
        self.seconds.iter().sum()
    }
}

#[cfg(not(target_arch = "wasm32"))]
mod clock {
    use super::*;
    use std::cell::RefCell;
    use std::time::Instant;

    /// The stages open on this thread (innermost last) and the totals.
    #[derive(Default)]
    pub(super) struct Profile {
        pub(super) open: Vec<(Stage, Instant)>,
        pub(super) times: StageTimes,
    }

    thread_local! {
        pub(super) static PROFILE: RefCell<Profile> = RefCell::new(Profile::default());
    }

    pub(super) fn enter(stage: Stage) -> bool {
        PROFILE.with(|p| {
            let mut p = p.borrow_mut();
            let now = Instant::now();
            if let Some(&(outer, since)) = p.open.last() {
                if outer.absorbs_nested() || outer == stage {
                    return false;
                }
                p.times.seconds[outer.index()] += (now - since).as_secs_f64();
            }
            p.times.entries[stage.index()] += 1;
            p.open.push((stage, now));
            true
        })
    }

    pub(super) fn leave() {
        PROFILE.with(|p| {
            let mut p = p.borrow_mut();
            let now = Instant::now();
            if let Some((stage, since)) = p.open.pop() {
                p.times.seconds[stage.index()] += (now - since).as_secs_f64();
            }
            if let Some(last) = p.open.last_mut() {
                last.1 = now;
            }
        })
    }

    pub(super) fn times() -> StageTimes {
        PROFILE.with(|p| p.borrow().times)
    }
}

/// Run `f` as `stage` (its time added to the stage's, paused while a nested stage runs).
#[inline]
pub fn timed<T>(stage: Stage, f: impl FnOnce() -> T) -> T {
    #[cfg(not(target_arch = "wasm32"))]
    {
        let entered = clock::enter(stage);
        let out = f();
        if entered {
            clock::leave();
        }
        out
    }
    #[cfg(target_arch = "wasm32")]
    {
        let _ = stage;
        f()
    }
}

/// The totals of every stage on this thread so far (all zero on wasm32).
pub fn stage_times() -> StageTimes {
    #[cfg(not(target_arch = "wasm32"))]
    {
        clock::times()
    }
    #[cfg(target_arch = "wasm32")]
    {
        StageTimes::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Nested stages pause the outer one; an absorbing stage keeps its callees' time.
    #[test]
    fn nested_stages_are_exclusive_and_absorbed_where_the_outer_absorbs() {
        let spin = |ms: u64| {
            let t = std::time::Instant::now();
            while t.elapsed().as_millis() < ms as u128 {}
        };
        let before = stage_times();
        timed(Stage::HybridTransient, || {
            spin(20);
            timed(Stage::HybridNewton, || spin(20));
        });
        timed(Stage::ContactLimit, || {
            timed(Stage::Collocation, || spin(20));
        });
        let after = stage_times();
        let d = |s: Stage| after.of(s) - before.of(s);
        // 20 ms each (a busy wait: at least that), within generous bounds for a loaded
        // machine; the nested collocation counts as the contact limit's.
        assert!((0.02..0.2).contains(&d(Stage::HybridTransient)));
        assert!((0.02..0.2).contains(&d(Stage::HybridNewton)));
        assert!((0.02..0.2).contains(&d(Stage::ContactLimit)));
        assert_eq!(d(Stage::Collocation), 0.0);
    }
}
