//! Dense vector kernels the factorisation and the solver share.

/// Largest |v_i| (0 for none; NaNs ignored, as `f64::max` does), eight lanes at a time. A
/// maximum does not depend on the order it is taken in, so this is the one-by-one fold's value
/// to the bit, without its chain of dependent comparisons.
pub fn norm_inf(v: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 8];
    let chunks = v.chunks_exact(8);
    let tail = chunks.remainder();
    for chunk in chunks {
        for (lane, x) in lanes.iter_mut().zip(chunk) {
            *lane = lane.max(x.abs());
        }
    }
    let tail_max = tail.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    lanes.iter().fold(tail_max, |a, &x| a.max(x))
}

/// `aᵀ b`, summed in order.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::norm_inf;

    /// The eight-lane maximum is the one-by-one fold's, to the bit: for every length up to
    /// three chunks and a tail, with negative zeros, infinities and NaNs (ignored) anywhere.
    #[test]
    fn norm_inf_in_lanes_is_the_sequential_maximum() {
        let specials = [-0.0, f64::NAN, f64::INFINITY, -1e300, 3.5];
        for len in 0..27 {
            for (s, &special) in specials.iter().enumerate() {
                let v: Vec<f64> = (0..len)
                    .map(|i| {
                        if (i + s) % 7 == 0 {
                            special
                        } else {
                            ((i * 37 + s) % 11) as f64 - 5.0
                        }
                    })
                    .collect();
                let sequential = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                assert_eq!(norm_inf(&v).to_bits(), sequential.to_bits(), "{v:?}");
            }
        }
    }
}
