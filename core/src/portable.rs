//! The transcendental functions of `f64`, computed by the pure-Rust [`libm`] crate rather than
//! the platform's C library, so that the estimator gives the same bits on every platform.
//!
//! `f64::sin` and its kin call the C runtime's `libm`: glibc on Linux, msvcrt or UCRT on
//! Windows, Apple's on macOS. They differ in the last bit for some arguments, and a filter
//! compounds that: the estimator FMU's positions on the same walk differed by up to 6e-11 m
//! between its Windows and Linux binaries before this module. Add, multiply, divide and
//! `sqrt` are IEEE-754 exact on every platform, and Rust does not fuse them, so with these
//! functions the estimator is bit for bit the same everywhere (docs/RESULTS.md, "The FMUs on
//! every platform").
//!
//! ```
//! use zupt_core::portable::Portable;
//! let x: f64 = 0.5;
//! assert_eq!(x.psin(), libm::sin(0.5));
//! assert!((x.psin() - x.sin()).abs() < 1e-15);
//! ```

/// `f64`'s transcendental functions from [`libm`]: `p` for portable.
pub trait Portable: Copy {
    /// Sine (rad).
    fn psin(self) -> Self;
    /// Cosine (rad).
    fn pcos(self) -> Self;
    /// Sine and cosine (rad).
    fn psin_cos(self) -> (Self, Self);
    /// Tangent (rad).
    fn ptan(self) -> Self;
    /// Arc sine (rad).
    fn pasin(self) -> Self;
    /// Arc cosine (rad).
    fn pacos(self) -> Self;
    /// Arc tangent (rad).
    fn patan(self) -> Self;
    /// Four-quadrant arc tangent of `self / x` (rad).
    fn patan2(self, x: Self) -> Self;
    /// `e^self`.
    fn pexp(self) -> Self;
    /// Natural logarithm.
    fn pln(self) -> Self;
    /// Base-10 logarithm.
    fn plog10(self) -> Self;
    /// `self^y`.
    fn ppowf(self, y: Self) -> Self;
    /// `√(self² + y²)` without overflow or underflow.
    fn phypot(self, y: Self) -> Self;
}

impl Portable for f64 {
    #[inline]
    fn psin(self) -> f64 {
        libm::sin(self)
    }
    #[inline]
    fn pcos(self) -> f64 {
        libm::cos(self)
    }
    #[inline]
    fn psin_cos(self) -> (f64, f64) {
        libm::sincos(self)
    }
    #[inline]
    fn ptan(self) -> f64 {
        libm::tan(self)
    }
    #[inline]
    fn pasin(self) -> f64 {
        libm::asin(self)
    }
    #[inline]
    fn pacos(self) -> f64 {
        libm::acos(self)
    }
    #[inline]
    fn patan(self) -> f64 {
        libm::atan(self)
    }
    #[inline]
    fn patan2(self, x: f64) -> f64 {
        libm::atan2(self, x)
    }
    #[inline]
    fn pexp(self) -> f64 {
        libm::exp(self)
    }
    #[inline]
    fn pln(self) -> f64 {
        libm::log(self)
    }
    #[inline]
    fn plog10(self) -> f64 {
        libm::log10(self)
    }
    #[inline]
    fn ppowf(self, y: f64) -> f64 {
        libm::pow(self, y)
    }
    #[inline]
    fn phypot(self, y: f64) -> f64 {
        libm::hypot(self, y)
    }
}
