//! The wind of a batch's runs gathered as lanes: their in-loop turbulence intervals and their
//! mean and drag models, for `kernel::with_wind` (which stays with the kernel it is called
//! from: in another module it lands in another codegen unit, and the kernel's code grows).

use crate::disturbance::{DragOf, Segment, ShearOf, Wind, WindOf};
use crate::num::{LaneCount, Lanes, Real, SupportedLaneCount, V3};
use crate::sim::ClosedLoop;

/// Every run's in-loop turbulence interval on the lanes, if each run of the batch has one
/// (read again whenever a run reaches a turbulence grid point).
pub fn turbulence_lanes<const N: usize>(loops: &[&ClosedLoop; N]) -> Option<Segment<Lanes<N>>>
where
    LaneCount<N>: SupportedLaneCount,
{
    let zero = Lanes::splat(0.0);
    let mut lanes = Segment {
        start_s: zero,
        interval_s: zero,
        at_start_m_s: V3::repeat(zero),
        at_end_m_s: V3::repeat(zero),
    };
    for (i, cl) in loops.iter().enumerate() {
        let s = cl.turbulence_segment()?;
        lanes.start_s.0[i] = s.start_s;
        lanes.interval_s.0[i] = s.interval_s;
        for k in 0..3 {
            lanes.at_start_m_s[k].0[i] = s.at_start_m_s[k];
            lanes.at_end_m_s[k].0[i] = s.at_end_m_s[k];
        }
    }
    Some(lanes)
}

/// The wind of a batch's runs on the lanes: its mean and drag models.
#[derive(Clone, Copy)]
pub struct LaneWind<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The mean winds (direction, ground, W20, shear).
    pub mean: WindOf<Lanes<N>>,
    /// The drag models.
    pub drag: DragOf<Lanes<N>>,
    /// Whether the runs' winds have a gust (all or none: `batchable`).
    pub gust: bool,
}

/// The winds of `loops`, lane by lane (`kernel::with_wind`); a lane without wind gets none
/// (no batch mixes them: `batchable`).
pub fn wind_lanes<const N: usize>(loops: &[&ClosedLoop; N]) -> LaneWind<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    let winds: [Option<&Wind>; N] = core::array::from_fn(|i| loops[i].disturbance().wind.as_ref());
    let mean = winds.map(|w| w.map(WindOf::of));
    let drag = winds.map(|w| w.map(|w| DragOf::of(&w.drag)));
    let lane = |f: &dyn Fn(usize) -> f64| Lanes::from_fn(f);
    let lanes3 = |f: &dyn Fn(usize, usize) -> f64| V3::from_fn(|k, _| lane(&|i| f(i, k)));
    let first = mean.iter().flatten().next();
    LaneWind {
        mean: WindOf {
            along: lanes3(&|i, k| mean[i].map_or(0.0, |m| m.along[k])),
            ground_z_m: lane(&|i| mean[i].map_or(0.0, |m| m.ground_z_m)),
            speed_20ft_m_s: lane(&|i| mean[i].map_or(0.0, |m| m.speed_20ft_m_s)),
            shear: match first.map(|m| m.shear) {
                None | Some(ShearOf::None) => ShearOf::None,
                Some(ShearOf::Linear(_)) => ShearOf::Linear(lane(&|i| match mean[i] {
                    Some(WindOf {
                        shear: ShearOf::Linear(g),
                        ..
                    }) => g,
                    _ => 0.0,
                })),
                Some(ShearOf::Logarithmic(_)) => ShearOf::Logarithmic(lane(&|i| match mean[i] {
                    Some(WindOf {
                        shear: ShearOf::Logarithmic(z0),
                        ..
                    }) => z0,
                    _ => 1.0,
                })),
            },
        },
        drag: DragOf {
            half_rho_cd: lane(&|i| drag[i].map_or(0.0, |d| d.half_rho_cd)),
            area_m2: lanes3(&|i, k| drag[i].map_or(0.0, |d| d.area_m2[k])),
            center_of_pressure_m: lanes3(&|i, k| {
                drag[i].map_or(0.0, |d| d.center_of_pressure_m[k])
            }),
            mass_kg: lane(&|i| drag[i].map_or(1.0, |d| d.mass_kg)),
        },
        gust: winds.iter().flatten().any(|w| w.gust.is_some()),
    }
}
