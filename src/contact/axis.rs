//! A uniform symmetric grid axis −max…max with 0 a node, shared by the tabulated contact
//! geometries ([`super::geometry_table_2d`], [`super::patch_table`]).

use crate::error::InputError;

/// A uniform axis: `n` points from `start` with step `step`, symmetric about 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Axis {
    pub start: f64,
    pub step: f64,
    pub n: usize,
}

impl Axis {
    /// Symmetric axis −max…max with a step close to `step` that divides `max` exactly;
    /// the single point 0 when `max` rounds to no step.
    pub fn symmetric(max: f64, step: f64) -> Self {
        let k = (max / step).round().max(0.0) as usize;
        let step = if k > 0 { max / k as f64 } else { step };
        Self {
            start: -(k as f64) * step,
            step,
            n: 2 * k + 1,
        }
    }

    /// Two axes from (range field, range, step field, step) of `source`: refuses a step
    /// that is not positive and finite (both steps checked first) and a range that is
    /// negative or not finite.
    pub fn checked_pair(
        source: &str,
        axes: [(&str, f64, &str, f64); 2],
    ) -> Result<[Self; 2], InputError> {
        for (_, _, field, step) in axes {
            if !(step.is_finite() && step > 0.0) {
                return Err(InputError::new(
                    source,
                    field,
                    "step must be positive and finite",
                ));
            }
        }
        for (field, max, _, _) in axes {
            if !(max.is_finite() && max >= 0.0) {
                return Err(InputError::new(
                    source,
                    field,
                    "range must be finite and non-negative",
                ));
            }
        }
        Ok(axes.map(|(_, max, _, step)| Self::symmetric(max, step)))
    }

    /// Value of point `i`, as its integer offset from the centre times the step (exactly
    /// mirror-symmetric: value(n − 1 − i) = −value(i)).
    pub fn value(&self, i: usize) -> f64 {
        (i as f64 - (self.n / 2) as f64) * self.step
    }

    /// Last point.
    pub fn end(&self) -> f64 {
        self.value(self.n - 1)
    }

    /// Position of `v` in grid units from the first point (unclamped).
    #[inline]
    pub fn grid(&self, v: f64) -> f64 {
        (v - self.start) / self.step
    }

    /// Cell index and fraction of `v`, clamped to the axis.
    #[inline]
    pub fn locate(&self, v: f64) -> (usize, f64) {
        if self.n < 2 {
            return (0, 0.0);
        }
        let last = self.n - 1;
        let x = self.grid(v).clamp(0.0, last as f64);
        let i = (x as usize).min(last - 1);
        (i, x - i as f64)
    }

    /// Cell index and fraction of grid position `x` ([`Self::grid`]), clamped to the axis;
    /// a position within 1e-9 of a point is that point, so that a point reproduces its
    /// entry exactly.
    #[inline]
    pub fn cell(&self, x: f64) -> (usize, f64) {
        let last = self.n.saturating_sub(1);
        if last == 0 {
            return (0, 0.0);
        }
        let x = if (x - x.round()).abs() < 1e-9 {
            x.round()
        } else {
            x
        }
        .clamp(0.0, last as f64);
        let i = (x as usize).min(last - 1);
        (i, x - i as f64)
    }
}
