//! No control: the environment force is commanded as it is.

use crate::controller::{
    check_force_limit, finish_step, hold_on_nonfinite, ActiveLimit, Controller, Diagnostics, Sample,
};
use crate::ParamError;

/// Pass-through: commands `F_e(n)` unchanged (saturated to `force_limit_n`).
/// With a stiff wall and the sampler/hold this is the unstable reference.
#[derive(Debug, Clone, Copy)]
pub struct PassThrough {
    force_limit_n: f64,
    diag: Diagnostics,
}

impl Default for PassThrough {
    fn default() -> Self {
        Self {
            force_limit_n: f64::INFINITY,
            diag: Diagnostics::default(),
        }
    }
}

impl PassThrough {
    /// Pass-through without saturation.
    pub fn new() -> Self {
        Self::default()
    }

    /// With a force saturation `force_limit_n > 0`.
    pub fn with_force_limit(mut self, force_limit_n: f64) -> Result<Self, ParamError> {
        self.force_limit_n = check_force_limit(force_limit_n)?;
        Ok(self)
    }
}

impl Controller for PassThrough {
    fn step(&mut self, sample: &Sample) -> f64 {
        if !sample.is_valid() {
            return hold_on_nonfinite(&mut self.diag);
        }
        let x = sample.position_m;
        let f = sample.env_force_n;
        let in_contact = x > 0.0 && f > 0.0;
        let k = if in_contact { f / x } else { 0.0 };
        let previous = self.diag.force_n;
        self.diag.in_contact = in_contact;
        self.diag.displayed_stiffness_n_per_m = k;
        self.diag.rendered_stiffness_n_per_m = k;
        self.diag.max_stiffness_n_per_m = f64::INFINITY;
        self.diag.active_limit = if in_contact {
            ActiveLimit::None
        } else {
            ActiveLimit::OutOfContact
        };
        let command = if in_contact { f } else { 0.0 };
        self.diag.uncompensated_force_n = command;
        finish_step(&mut self.diag, command, self.force_limit_n, previous)
    }

    fn reset(&mut self) {
        self.diag = Diagnostics::default();
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }

    fn name(&self) -> &'static str {
        "passthrough"
    }
}
