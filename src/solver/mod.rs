//! Stiff ODE integration.
//!
//! The integrator is a linearly implicit one-step Rosenbrock method
//! ([`rosenbrock::Rosenbrock`], tableaus RODAS4, RODAS3, Rodas5P) with
//! embedded error estimate and adaptive step size. Being a one-step method it
//! keeps no history between calls, so an FMU can call it once per
//! communication interval and inputs may jump between calls at no cost.
//!
//! The linear algebra belongs to the problem: the solver never sees a matrix.
//! It asks the problem ([`StiffSystem`]) to evaluate its Jacobian, to factor
//! the iteration matrix `W = I - gamma*h*J`, and to solve with that
//! factorization. The ankle model exploits its arrow-shaped Jacobian there;
//! generic test problems can embed [`dense::DenseJacobian`]; problems shaped like
//! the ankle (one joint block coupled to independent small blocks) use
//! [`arrow::ArrowJacobian`].

pub mod arrow;
pub mod dense;
pub mod rosenbrock;

pub use dense::DenseJacobian;
pub use rosenbrock::{Method, Rosenbrock, Settings, SolverError, Stats};

/// A system of ODEs `dy/dt = f(t, y)` together with its own linear algebra.
///
/// Formulation: the solver factors `W = I - gamma_h * J`, where
/// `gamma_h = gamma * h` (method constant times step size). This is the form
/// `W` takes when multiplied through by `gamma*h` from Hairer's
/// `I/(gamma h) - J`; it is preferred here because it stays well scaled as
/// `h -> 0` (it tends to `I` instead of blowing up like `1/h`), which suits
/// block factorizations with small pivots. The solver rescales the stage
/// right-hand sides accordingly.
///
/// Call order within a step, per the solver: `rhs_and_jacobian` at the step
/// start, then `factor` (possibly several times with different `gamma_h`
/// after rejected steps, reusing the stored Jacobian), then `rhs` and
/// `solve` per stage.
pub trait StiffSystem {
    /// Number of states.
    fn dim(&self) -> usize;
    /// dy/dt = f(t, y). Writes dydt (len dim). May produce non-finite values;
    /// the solver treats that as a failed step.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]);
    /// Evaluate and store (inside self) the Jacobian df/dy at (t, y), and
    /// df/dt into `dfdt` (zeros for autonomous systems).
    fn jacobian(&mut self, t: f64, y: &[f64], dfdt: &mut [f64]);
    /// [`StiffSystem::rhs`] and [`StiffSystem::jacobian`] at one point: `f`
    /// into `dydt`, `J` stored, `df/dt` into `dfdt`. The solver calls this at
    /// the start of every step. A system whose Jacobian pass yields `f` as a
    /// by-product (forward-mode dual numbers) overrides it to spare the
    /// separate evaluation; the result must equal the two calls'.
    fn rhs_and_jacobian(&mut self, t: f64, y: &[f64], dydt: &mut [f64], dfdt: &mut [f64]) {
        self.rhs(t, y, dydt);
        self.jacobian(t, y, dfdt);
    }
    /// Factor `W = I - gamma_h * J` with the stored Jacobian. Return false if
    /// W is singular or not finite.
    fn factor(&mut self, gamma_h: f64) -> bool;
    /// Solve `W x = b` in place with the last factorization.
    fn solve(&mut self, b: &mut [f64]);
    /// Number of event indicators: functions of (t, y) whose sign change
    /// marks a switch in `f` (a kink or a jump). The solver ends a step at
    /// each sign change instead of stepping across it. Default: none.
    fn event_count(&self) -> usize {
        0
    }
    /// The event indicators at (t, y) into `z` (length `event_count`). The
    /// solver asks for them at each step's start right after
    /// `rhs_and_jacobian` there, so a system may reuse that evaluation.
    fn event_indicators(&self, _t: f64, _y: &[f64], _z: &mut [f64]) {}
    /// Called once per accepted step with the solution there: what the
    /// system wants to observe of its solution (guards that act, ranges
    /// left) belongs here, not in `rhs`, which also sees trial stages and
    /// rejected steps.
    fn accepted(&mut self, _t: f64, _y: &[f64]) {}
}
