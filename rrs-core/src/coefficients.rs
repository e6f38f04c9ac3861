//! The activation's polynomial coefficients, as `f64` tables (lowest degree first), fitted by
//! `rrs-core/tools/fit_activation.py`. Every numeric type converts them to its own
//! representation (the floats and fixed-point impls of [`Real`](crate::Real), and the
//! integer kernels of `q16.rs`); this file depends on nothing.

/// Coefficients of `p(f) ~ 2^-f` on `[0, 1]`, lowest degree first; `max |p - 2^-f| = 1.7e-9`.
pub(crate) const EXP2_NEG: [f64; 7] = [
    1.0,
    -0.6931470790618464,
    0.24022456113746335,
    -0.0554915743611424,
    0.009580680108366152,
    -0.001275992095104804,
    0.00010940427226407206,
];

/// Coefficients of `q(e) ~ ln(1 + e) / e` on `[0, 1]`, lowest degree first;
/// `max |e q(e) - ln(1 + e)| = 4.1e-7`.
pub(crate) const LOG1P_RATIO: [f64; 7] = [
    1.0,
    -0.49975476031458377,
    0.32977864319108485,
    -0.22991749640407513,
    0.14015040267437118,
    -0.05888928443207734,
    0.011779950752595858,
];

/// Coefficients of `P(w) ~ 2^(w - 1)` on `[0, 1]` (so `2^-f = P(1 - f)`), lowest degree first,
/// all positive: `P(0) = 1/2` and `P(1) = 1` (exactly, after rounding to `Q2.30`);
/// `max |P - 2^(w-1)| = 3.3e-11`. Positive coefficients make a floor-rounded evaluation
/// non-decreasing in `w`, and the exact ends make `e^-|u|` non-increasing across the seams.
pub(crate) const EXP2_POS: [f64; 8] = [
    0.5,
    0.34657359294371465,
    0.12011318681641499,
    0.027752617781904576,
    0.004806813278834525,
    0.000671461711299684,
    7.149602464833621e-05,
    1.0831443180620015e-05,
];

/// Coefficients of `Q(t) ~ -ln(1 - t) / t` on `[0, 1/2]`, lowest degree first, all non-negative
/// (`Q(0) = 1`); `max |t Q(t) + ln(1 - t)| = 2.1e-7`. `softplus(u) = -ln(1 - t)` with
/// `t = sigmoid(u)`, for `u < 0`.
pub(crate) const LOG1M_POS: [f64; 8] = [
    1.0,
    0.4999241085205954,
    0.3362085424447831,
    0.22033064265583782,
    0.32111510516756353,
    2.5608350668154844e-08,
    6.745675949859724e-08,
    0.5975957150466477,
];

/// Coefficients of `R(y) ~ atanh(sqrt y) / sqrt y` on `[0, 1/9]`, lowest degree first, all
/// positive (`R(0) = 1`); `max |2 z R(z^2) - 2 atanh z| = 4.5e-11` for `z` in `[0, 1/3]`.
/// `-ln(tau) = 2 atanh((1 - tau) / (1 + tau))`, for `softplus(u) = -ln(sigmoid(-u))`, `u >= 0`.
pub(crate) const ATANH_POS: [f64; 8] = [
    1.0,
    0.3333334107732802,
    0.1999920203489027,
    0.14314148979739547,
    0.10657663750077867,
    0.12345198878848164,
    0.0,
    0.0,
];
