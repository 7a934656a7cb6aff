//! The CPU's vector instructions for the hot loops, chosen at run time.
//!
//! A build for the x86-64 baseline vectorises with SSE2 only: two `f64` lanes. The dense
//! kernels of the factorisation, the tapes' eight-lane evaluation and the sparse products gain
//! about a third of a whole run's time from AVX2 or AVX-512 (docs/decisions.md, "The CPU's
//! vector instructions at run time"). [`vectorized`] runs a [`Kernel`] compiled a second and a
//! third time with those instruction sets enabled and picks the copy the CPU can run, per call,
//! so that one binary (or a crate that depends on sturdy, built with no flags) is fast on any
//! x86-64 machine. No option that changes floating-point results is enabled (no contraction into
//! fused multiply-adds, no reassociation): the three copies give the same bits.
//!
//! What the kernel calls is compiled with its instructions only where it is inlined into it:
//! the functions of a hot loop are marked `#[inline(always)]`.

/// A piece of work to run with [`vectorized`]: its arguments as fields, its body in `run`,
/// which must be `#[inline(always)]` (with what it calls) to be compiled for the wider
/// instructions. (A closure would do as well if its body could be marked so; attributes on
/// closure expressions are not stable Rust.)
pub trait Kernel {
    /// What the work returns.
    type Output;
    /// The work.
    fn run(self) -> Self::Output;
}

/// Runs `kernel` with the widest vector instructions this CPU has among AVX-512 (F, VL, DQ,
/// BW, CD) and AVX2, or as built where it has neither (or on another architecture).
#[inline(always)]
pub fn vectorized<K: Kernel>(kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    {
        match level() {
            // SAFETY: `level` found the instructions these functions are compiled with.
            Level::Avx512 => return unsafe { with_avx512(kernel) },
            Level::Avx2 => return unsafe { with_avx2(kernel) },
            Level::Baseline => {}
        }
    }
    kernel.run()
}

#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Level {
    Baseline,
    Avx2,
    Avx512,
}

/// The CPU's level, detected once.
#[cfg(target_arch = "x86_64")]
fn level() -> Level {
    use std::sync::atomic::{AtomicU8, Ordering};
    static LEVEL: AtomicU8 = AtomicU8::new(0);
    match LEVEL.load(Ordering::Relaxed) {
        1 => Level::Baseline,
        2 => Level::Avx2,
        3 => Level::Avx512,
        _ => {
            let avx2 = std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("bmi1")
                && std::arch::is_x86_feature_detected!("bmi2")
                && std::arch::is_x86_feature_detected!("lzcnt")
                && std::arch::is_x86_feature_detected!("popcnt");
            let avx512 = avx2
                && std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512vl")
                && std::arch::is_x86_feature_detected!("avx512dq")
                && std::arch::is_x86_feature_detected!("avx512bw")
                && std::arch::is_x86_feature_detected!("avx512cd");
            let level = match (avx512, avx2) {
                (true, _) => Level::Avx512,
                (false, true) => Level::Avx2,
                _ => Level::Baseline,
            };
            LEVEL.store(level as u8 + 1, Ordering::Relaxed);
            level
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,avx,sse4.2,sse4.1,ssse3,sse3,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn with_avx2<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(
    enable = "avx512f,avx512vl,avx512dq,avx512bw,avx512cd,avx2,avx,sse4.2,sse4.1,ssse3,sse3,bmi1,bmi2,lzcnt,popcnt"
)]
unsafe fn with_avx512<K: Kernel>(kernel: K) -> K::Output {
    kernel.run()
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Dot<'a>(&'a [f64]);

    impl Kernel for Dot<'_> {
        type Output = f64;
        #[inline(always)]
        fn run(self) -> f64 {
            let mut s = [0.0f64; 8];
            for c in self.0.chunks_exact(8) {
                for l in 0..8 {
                    s[l] += c[l] * c[(l + 3) % 8] + 0.5;
                }
            }
            s.iter().sum::<f64>()
        }
    }

    /// The three copies of a reduction give the same bits: no contraction, no reassociation.
    #[test]
    fn every_level_gives_the_same_bits() {
        let x: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.37).sin() * 1e3).collect();
        let plain = Dot(&x).run();
        assert_eq!(vectorized(Dot(&x)).to_bits(), plain.to_bits());
        #[cfg(target_arch = "x86_64")]
        {
            if level() != Level::Baseline {
                assert_eq!(unsafe { with_avx2(Dot(&x)) }.to_bits(), plain.to_bits());
            }
            if level() == Level::Avx512 {
                assert_eq!(unsafe { with_avx512(Dot(&x)) }.to_bits(), plain.to_bits());
            }
        }
    }
}
