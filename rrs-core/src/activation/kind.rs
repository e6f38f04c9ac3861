//! Which evaluation of the activation a shaper uses (depends on nothing).

/// How the activation is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Activation {
    /// Closed form through libm: floats only.
    Exact,
    /// Exp/log-free polynomial evaluation: every type, the only one in fixed point.
    Rational,
}
