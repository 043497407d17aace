//! The run's in-loop Dryden turbulence: started with the closed loop's initial state, read
//! at every evaluation, advanced at each accepted point that passes a grid point.

use super::{ClosedLoop, LoopState};
use crate::disturbance::{DrydenField, DrydenFieldSpec, Turbulence, Wind};
use crate::math::Vec3;
use crate::model::PlantState;
use nalgebra::{allocator::Allocator, DefaultAllocator, Dim};

impl<'a> ClosedLoop<'a> {
    /// The wind and its in-loop turbulence's specification, when the run's wind has one.
    pub(super) fn in_loop_turbulence(&self) -> Option<(&'a Wind, DrydenFieldSpec)> {
        let wind = self.disturbance.wind.as_ref()?;
        match &wind.turbulence {
            Some(Turbulence::InLoop(spec)) => Some((wind, *spec)),
            _ => None,
        }
    }

    /// The turbulence (u, v, w) at `t_s`: the in-loop field's, or the drawn series', m/s.
    pub fn turbulence_uvw(&self, t_s: f64) -> Vec3 {
        match &*self.turbulence.borrow() {
            Some(field) => field.at(t_s),
            None => self.disturbance.series_turbulence(t_s),
        }
    }

    /// The in-loop turbulence's current interval, if the run has one (what
    /// [`ClosedLoop::turbulence_uvw`] reads until [`ClosedLoop::reached`] draws the next).
    pub fn turbulence_segment(&self) -> Option<crate::disturbance::Segment<f64>> {
        self.turbulence.borrow().as_ref().map(DrydenField::segment)
    }

    /// Time of the next grid point of the in-loop turbulence, if there is one, s.
    pub fn next_turbulence_grid_s(&self) -> Option<f64> {
        self.turbulence
            .borrow()
            .as_ref()
            .map(DrydenField::next_grid_s)
    }

    /// The run reached the accepted point (`t_s`, `y`): the in-loop turbulence draws every
    /// interval whose grid point it passed (within a millionth of an interval).
    /// (A vector too short to hold the plant's states reaches nothing.) True when it drew a
    /// grid point.
    pub fn reached<D: Dim>(&self, t_s: f64, y: &LoopState<D>) -> bool
    where
        DefaultAllocator: Allocator<D>,
    {
        let Some(plant) = y.as_slice().get(..PlantState::DIM) else {
            return false;
        };
        self.reached_with(t_s, || PlantState::from_slice(plant))
    }

    /// [`ClosedLoop::reached`] with the plant's state at the point from `plant`, called only
    /// when a grid point is due (a batch of lanes builds no state off the grid). True when
    /// it drew one (the turbulence's interval changed).
    pub fn reached_with(&self, t_s: f64, plant: impl FnOnce() -> PlantState) -> bool {
        let mut field = self.turbulence.borrow_mut();
        let Some(f) = field.as_mut() else {
            return false;
        };
        // Most steps pass no grid point: they test that alone.
        if !f.due(t_s) {
            return false;
        }
        let Some((wind, _)) = self.in_loop_turbulence() else {
            return false;
        };
        let plant = plant();
        while f.due(t_s) {
            let air = wind.air_at(t_s, &plant.position_m, &plant.velocity_m_s, &f.at(t_s));
            f.reach_grid_point(air.altitude_m, air.airspeed_m_s);
        }
        true
    }
}
