//! The lanes' masks and checks: `LaneMask<N>`, one all-ones or zero word per lane as a vector
//! comparison gives it, and `LaneFlags<N>`, the lanes that failed a check of the core.

// Indexed loops over the lanes are the form the compiler vectorizes.
#![allow(clippy::needless_range_loop)]

use super::lanes::{LaneCount, Lanes, SupportedLaneCount};
use super::{Checks, Mask};

/// A lane mask as a vector comparison gives it: all ones in a lane where it holds, zero
/// elsewhere (ORed and tested in vector registers, unlike `[bool; N]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LaneMask<const N: usize>(pub [u64; N]);

impl<const N: usize> LaneMask<N> {
    /// All ones for `true`, zero for `false`.
    #[inline(always)]
    pub(super) fn word(holds: bool) -> u64 {
        u64::from(holds).wrapping_neg()
    }

    /// Lane i holds where `holds(i)`.
    #[inline(always)]
    pub fn from_fn(holds: impl Fn(usize) -> bool) -> Self {
        Self(core::array::from_fn(|i| Self::word(holds(i))))
    }

    /// Whether lane `i` holds.
    #[inline(always)]
    pub fn lane(self, i: usize) -> bool {
        self.0[i] != 0
    }
}

impl<const N: usize> Default for LaneMask<N> {
    fn default() -> Self {
        Self([0; N])
    }
}

impl<const N: usize> Mask for LaneMask<N> {
    #[inline(always)]
    fn or(self, other: Self) -> Self {
        let mut out = self.0;
        for i in 0..N {
            out[i] |= other.0[i];
        }
        Self(out)
    }
    #[inline(always)]
    fn and(self, other: Self) -> Self {
        let mut out = self.0;
        for i in 0..N {
            out[i] &= other.0[i];
        }
        Self(out)
    }
    #[inline(always)]
    fn not(self) -> Self {
        Self(self.0.map(|w| !w))
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.0.iter().fold(0, |acc, w| acc | w) != 0
    }
    #[inline(always)]
    fn lane(self, i: usize) -> bool {
        LaneMask::lane(self, i)
    }
    #[inline(always)]
    fn splat(holds: bool) -> Self {
        Self([Self::word(holds); N])
    }
}

/// The lane build's checks: the lanes that failed one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LaneFlags<const N: usize>(pub LaneMask<N>);

impl<const N: usize> LaneFlags<N> {
    /// Whether lane `i` failed a check.
    #[inline(always)]
    pub fn failed(&self, i: usize) -> bool {
        self.0.lane(i)
    }
}

impl<const N: usize, C> Checks<Lanes<N>, C> for LaneFlags<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    #[inline(always)]
    fn flag(&mut self, fails: LaneMask<N>, _cause: impl FnOnce() -> C) {
        self.0 = self.0.or(fails);
    }
}
