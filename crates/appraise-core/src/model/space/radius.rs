//! The neutral test without a square root: the squared radius against a
//! threshold that decides exactly as the radius would.

/// The smallest `x` with `sqrt(x) >= radius`. The correctly rounded square
/// root never decreases, so for any `x`, `sqrt(x) < radius` exactly when
/// `x` is below it (NaN on both sides for a NaN radius).
pub fn neutral_threshold(radius: f64) -> f64 {
    if radius.is_nan() {
        return f64::NAN;
    }
    if radius <= 0.0 {
        return 0.0;
    }
    let mut t = radius * radius;
    while t > 0.0 && below(t).sqrt() >= radius {
        t = below(t);
    }
    while t.sqrt() < radius {
        t = above(t);
    }
    t
}

/// The float just above a non-negative `x` (infinity for infinity).
fn above(x: f64) -> f64 {
    if x == f64::INFINITY {
        x
    } else {
        f64::from_bits(x.abs().to_bits() + 1)
    }
}

/// The float just below a positive `x` (0 for 0).
fn below(x: f64) -> f64 {
    if x > 0.0 { f64::from_bits(x.to_bits() - 1) } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::{above, below, neutral_threshold};

    /// Below the threshold is below the radius, for squared radii on both
    /// sides of it, at every scale, and for the odd ones.
    #[test]
    fn the_squared_radius_decides_as_the_radius_does() {
        let mut radii = vec![0.1, 0.2, 0.05, 1.5, 1.0, 0.3, 1e-300, 5e-324, 1e200, 1.7e308, 0.0, -0.1];
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..2_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            radii.push((state >> 11) as f64 / (1u64 << 53) as f64 * 2.0);
        }
        for r in radii {
            let t = neutral_threshold(r);
            let mut xs = vec![0.0, -0.0, f64::INFINITY, f64::NAN, r * r];
            let (mut up, mut down) = (t, t);
            for _ in 0..4 {
                xs.extend([up, down]);
                up = above(up);
                down = below(down);
            }
            // A squared radius is never negative.
            for x in xs.into_iter().filter(|x| x.is_nan() || *x >= 0.0) {
                assert_eq!(
                    x.sqrt() < r,
                    x < t,
                    "radius {r:e}, squared radius {x:e}, threshold {t:e}"
                );
            }
        }
        assert!(neutral_threshold(f64::NAN).is_nan());
    }
}
