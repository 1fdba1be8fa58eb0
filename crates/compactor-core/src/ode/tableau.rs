//! The Dormand–Prince 5(4) tableau and its continuous extension.
//!
//! J. R. Dormand and P. J. Prince, "A family of embedded Runge–Kutta formulae",
//! J. Comput. Appl. Math. 6 (1980) 19–26. Dense-output coefficients of order 4 as in
//! E. Hairer, S. P. Nørsett and G. Wanner, *Solving Ordinary Differential Equations I*,
//! 2nd ed., Springer 1993, section II.6 (their code `dopri5`, routine `contd5`).
//!
//! The method is FSAL (first same as last): the seventh stage is evaluated at the new
//! solution and is the first stage of the next step.

/// Node `c2`: stage 2 is evaluated at `t + c2 h`.
pub(crate) const C2: f64 = 1.0 / 5.0;
/// Node `c3`: stage 3 is evaluated at `t + c3 h`.
pub(crate) const C3: f64 = 3.0 / 10.0;
/// Node `c4`: stage 4 is evaluated at `t + c4 h`.
pub(crate) const C4: f64 = 4.0 / 5.0;
/// Node `c5`: stage 5 is evaluated at `t + c5 h`.
pub(crate) const C5: f64 = 8.0 / 9.0;

/// Coupling `a21`: stage 1's weight in stage 2.
pub(crate) const A21: f64 = 1.0 / 5.0;
/// Coupling `a31`: stage 1's weight in stage 3.
pub(crate) const A31: f64 = 3.0 / 40.0;
/// Coupling `a32`: stage 2's weight in stage 3.
pub(crate) const A32: f64 = 9.0 / 40.0;
/// Coupling `a41`: stage 1's weight in stage 4.
pub(crate) const A41: f64 = 44.0 / 45.0;
/// Coupling `a42`: stage 2's weight in stage 4.
pub(crate) const A42: f64 = -56.0 / 15.0;
/// Coupling `a43`: stage 3's weight in stage 4.
pub(crate) const A43: f64 = 32.0 / 9.0;
/// Coupling `a51`: stage 1's weight in stage 5.
pub(crate) const A51: f64 = 19372.0 / 6561.0;
/// Coupling `a52`: stage 2's weight in stage 5.
pub(crate) const A52: f64 = -25360.0 / 2187.0;
/// Coupling `a53`: stage 3's weight in stage 5.
pub(crate) const A53: f64 = 64448.0 / 6561.0;
/// Coupling `a54`: stage 4's weight in stage 5.
pub(crate) const A54: f64 = -212.0 / 729.0;
/// Coupling `a61`: stage 1's weight in stage 6.
pub(crate) const A61: f64 = 9017.0 / 3168.0;
/// Coupling `a62`: stage 2's weight in stage 6.
pub(crate) const A62: f64 = -355.0 / 33.0;
/// Coupling `a63`: stage 3's weight in stage 6.
pub(crate) const A63: f64 = 46732.0 / 5247.0;
/// Coupling `a64`: stage 4's weight in stage 6.
pub(crate) const A64: f64 = 49.0 / 176.0;
/// Coupling `a65`: stage 5's weight in stage 6.
pub(crate) const A65: f64 = -5103.0 / 18656.0;
/// Fifth-order weights (= the seventh stage's row, FSAL).
pub(crate) const B1: f64 = 35.0 / 384.0;
/// Fifth-order weight `b3` of stage 3.
pub(crate) const B3: f64 = 500.0 / 1113.0;
/// Fifth-order weight `b4` of stage 4.
pub(crate) const B4: f64 = 125.0 / 192.0;
/// Fifth-order weight `b5` of stage 5.
pub(crate) const B5: f64 = -2187.0 / 6784.0;
/// Fifth-order weight `b6` of stage 6.
pub(crate) const B6: f64 = 11.0 / 84.0;

/// Error weights: fifth-order minus embedded fourth-order solution.
pub(crate) const E1: f64 = 71.0 / 57600.0;
/// Error weight `e3` of stage 3 (fifth minus fourth order).
pub(crate) const E3: f64 = -71.0 / 16695.0;
/// Error weight `e4` of stage 4 (fifth minus fourth order).
pub(crate) const E4: f64 = 71.0 / 1920.0;
/// Error weight `e5` of stage 5 (fifth minus fourth order).
pub(crate) const E5: f64 = -17253.0 / 339200.0;
/// Error weight `e6` of stage 6 (fifth minus fourth order).
pub(crate) const E6: f64 = 22.0 / 525.0;
/// Error weight `e7` of stage 7 (fifth minus fourth order).
pub(crate) const E7: f64 = -1.0 / 40.0;

/// Dense-output weights (Hairer's `d1..d7`).
pub(crate) const D1: f64 = -12715105075.0 / 11282082432.0;
/// Dense-output weight `d3` of stage 3 (Hairer's `contd5`).
pub(crate) const D3: f64 = 87487479700.0 / 32700410799.0;
/// Dense-output weight `d4` of stage 4 (Hairer's `contd5`).
pub(crate) const D4: f64 = -10690763975.0 / 1880347072.0;
/// Dense-output weight `d5` of stage 5 (Hairer's `contd5`).
pub(crate) const D5: f64 = 701980252875.0 / 199316789632.0;
/// Dense-output weight `d6` of stage 6 (Hairer's `contd5`).
pub(crate) const D6: f64 = -1453857185.0 / 822651844.0;
/// Dense-output weight `d7` of stage 7 (Hairer's `contd5`).
pub(crate) const D7: f64 = 69997945.0 / 29380423.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_sum_to_nodes_and_weights_to_one() {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
        assert!(close(A21, C2));
        assert!(close(A31 + A32, C3));
        assert!(close(A41 + A42 + A43, C4));
        assert!(close(A51 + A52 + A53 + A54, C5));
        assert!(close(A61 + A62 + A63 + A64 + A65, 1.0));
        assert!(close(B1 + B3 + B4 + B5 + B6, 1.0));
        assert!(close(E1 + E3 + E4 + E5 + E6 + E7, 0.0));
        assert!(close(D1 + D3 + D4 + D5 + D6 + D7, 0.0));
    }
}
