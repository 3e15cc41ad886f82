//! `Rosenbrock::integrate` performs no heap allocation.
//!
//! A counting global allocator (it applies to this whole test binary, hence
//! a separate file) counts allocations made on the current thread while a
//! flag is set. The test problem is Van der Pol with a hand-written 2x2
//! solve, so the problem itself does not allocate either.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

use ankle::solver::{Method, Rosenbrock, Settings, SolverError, StiffSystem};

struct Counting;

static ALLOCS: AtomicU64 = AtomicU64::new(0);
thread_local! {
    static ACTIVE: Cell<bool> = const { Cell::new(false) };
}

fn note() {
    if ACTIVE.try_with(|a| a.get()).unwrap_or(false) {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Count allocations on this thread during `f`.
fn count<R>(f: impl FnOnce() -> R) -> (R, u64) {
    let before = ALLOCS.load(Ordering::Relaxed);
    ACTIVE.with(|a| a.set(true));
    let r = f();
    ACTIVE.with(|a| a.set(false));
    (r, ALLOCS.load(Ordering::Relaxed) - before)
}

/// Van der Pol (`mu` given) or, with `blow_up`, `y1' = y1^2` — with an
/// explicit 2x2 inverse of `W = I - gamma_h J`.
struct Vdp {
    mu: f64,
    blow_up: bool,
    j: [[f64; 2]; 2],
    winv: [[f64; 2]; 2],
}

impl StiffSystem for Vdp {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        if self.blow_up {
            dy[0] = y[0] * y[0];
            dy[1] = 0.0;
        } else {
            dy[0] = y[1];
            dy[1] = self.mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
        }
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], dfdt: &mut [f64]) {
        self.j = if self.blow_up {
            [[2.0 * y[0], 0.0], [0.0, 0.0]]
        } else {
            [
                [0.0, 1.0],
                [
                    -2.0 * self.mu * y[0] * y[1] - 1.0,
                    self.mu * (1.0 - y[0] * y[0]),
                ],
            ]
        };
        dfdt.fill(0.0);
    }
    fn factor(&mut self, gh: f64) -> bool {
        let a = 1.0 - gh * self.j[0][0];
        let b = -gh * self.j[0][1];
        let c = -gh * self.j[1][0];
        let d = 1.0 - gh * self.j[1][1];
        let det = a * d - b * c;
        if !(det.is_finite() && det != 0.0) {
            return false;
        }
        self.winv = [[d / det, -b / det], [-c / det, a / det]];
        true
    }
    fn solve(&mut self, b: &mut [f64]) {
        let (x0, x1) = (b[0], b[1]);
        b[0] = self.winv[0][0] * x0 + self.winv[0][1] * x1;
        b[1] = self.winv[1][0] * x0 + self.winv[1][1] * x1;
    }
}

#[test]
fn integrate_does_not_allocate() {
    for method in [Method::Rodas4, Method::Rodas5P] {
        check(method);
    }
    // Sanity: the counter works.
    let (_v, n) = count(|| std::hint::black_box(vec![1u8; 16]));
    assert!(n >= 1);
}

fn check(method: Method) {
    let mut sys = Vdp {
        mu: 1000.0,
        blow_up: false,
        j: [[0.0; 2]; 2],
        winv: [[0.0; 2]; 2],
    };
    let mut set = Settings::new(2, 1e-6, 1e-6);
    set.method = method;
    let mut s = Rosenbrock::new(2, set);
    let mut y = [2.0, 0.0];
    // Includes the first call (initial-step heuristic) and 3000 calls over
    // about two limit-cycle periods, with rejections.
    let (res, n) = count(|| {
        for k in 0..3000 {
            s.integrate(&mut sys, k as f64, (k + 1) as f64, &mut y)?;
        }
        Ok::<(), SolverError>(())
    });
    assert_eq!(res, Ok(()));
    let st = s.stats();
    println!(
        "{method:?} alloc test (vdp mu=1000, 3000 calls): {n} allocations; \
         accepted {} rejected {} rhs {}",
        st.accepted, st.rejected, st.rhs_evals
    );
    assert!(st.rejected > 0, "want the rejection path exercised");
    assert_eq!(n, 0, "{method:?}: integrate allocated {n} times");

    // Error path: blow-up.
    sys.blow_up = true;
    let mut y = [1.0, 0.0];
    s.reset();
    let (res, n) = count(|| s.integrate(&mut sys, 0.0, 2.0, &mut y));
    assert!(matches!(res, Err(SolverError::StepSizeTooSmall { .. })));
    assert_eq!(n, 0, "{method:?}: allocated {n} times on the error path");
}
