//! Controllers built once per configuration, for the many runs of a sweep or a fault
//! matrix.
//!
//! Building a controller derives its constants from the device, the period and the
//! compensator: C1's and C2's α and rate-boundary coefficients, C3's cap (which
//! evaluates the resonant damping of the sampled loop a few hundred times,
//! `haptic_iss_core::weighted::resonant_static_limit`). A sweep over wall stiffnesses
//! or faults asks for the same configuration again and again; [`ControllerCache`]
//! builds each once and hands out copies in their initial state, equal to the bit to a
//! controller built afresh.

use haptic_iss_core::controllers::{AnyController, ControllerKind, ControllerSpec};
use haptic_iss_core::{AnyEnvironment, HuntCrossley, ParamError};

/// Built controllers by configuration (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct ControllerCache {
    built: Vec<(ControllerSpec, AnyController)>,
}

impl ControllerCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The controller `spec` describes, as [`AnyController::from_spec`] builds it: from
    /// the cache when a spec with the same configuration was built before.
    ///
    /// Only the virtual coupling reads the spec's environment (its proxy lives in it), so
    /// for every other kind specs that differ in the environment alone share one entry:
    /// a sweep over wall stiffnesses builds each of those controllers once.
    pub fn controller(&mut self, spec: &ControllerSpec) -> Result<AnyController, ParamError> {
        let i = self.index(spec)?;
        Ok(self.built[i].1)
    }

    /// Where [`controller`](Self::controller)'s entry for `spec` is kept, built if new: a
    /// run list holds the index and [`get`](Self::get) lends the controller, so the
    /// controller (C4's ladder is tens of kB) is copied once, into its run.
    pub fn index(&mut self, spec: &ControllerSpec) -> Result<usize, ParamError> {
        let key = configuration(spec);
        if let Some(i) = self.built.iter().position(|(k, _)| *k == key) {
            return Ok(i);
        }
        let c = AnyController::from_spec(&key)?;
        self.built.push((key, c));
        Ok(self.built.len() - 1)
    }

    /// The controller at `index` (from [`index`](Self::index)).
    pub fn get(&self, index: usize) -> Option<&AnyController> {
        self.built.get(index).map(|(_, c)| c)
    }

    /// Controllers built so far (distinct configurations).
    pub fn len(&self) -> usize {
        self.built.len()
    }

    /// True when nothing was built yet.
    pub fn is_empty(&self) -> bool {
        self.built.is_empty()
    }
}

/// `spec` with the fields its kind does not read set to one value, so that equal
/// configurations compare equal.
fn configuration(spec: &ControllerSpec) -> ControllerSpec {
    let mut key = *spec;
    if key.kind != ControllerKind::VirtualCoupling {
        key.environment = AnyEnvironment::HuntCrossley(HuntCrossley::PAPER);
    }
    key
}

#[cfg(test)]
mod tests {
    use super::*;
    use haptic_iss_core::{Compensator, DeviceParams, LinearWall, SamplingPeriod};

    /// Every float in its shortest round-trip form: equal strings, equal bits.
    fn exact(c: &AnyController) -> String {
        format!("{c:?}")
    }

    /// A cached controller equals one built afresh from the same spec, for every kind,
    /// device, period, compensator and environment; kinds that ignore the environment
    /// share one entry across walls, the virtual coupling gets one per wall.
    #[test]
    fn cached_controllers_equal_fresh_ones_to_the_bit() {
        let mut cache = ControllerCache::new();
        let devices = [DeviceParams::OMEGA7, DeviceParams::new(0.1, 2.0, 0.05).unwrap()];
        let periods = [SamplingPeriod::PAPER, SamplingPeriod::new(0.001).unwrap()];
        let compensators = [Compensator::exact_foh_inverse(), Compensator::paper_rounded()];
        let walls = [
            AnyEnvironment::HuntCrossley(HuntCrossley::PAPER),
            AnyEnvironment::Linear(LinearWall::new(300.0, 0.0).unwrap()),
            AnyEnvironment::Linear(LinearWall::new(8000.0, 1.0).unwrap()),
        ];
        let mut asked = 0;
        for kind in ControllerKind::ALL {
            for device in devices {
                for period in periods {
                    for compensator in compensators {
                        for environment in walls {
                            let spec = ControllerSpec {
                                device,
                                period,
                                compensator,
                                environment,
                                ..ControllerSpec::paper(kind)
                            };
                            let fresh = AnyController::from_spec(&spec).unwrap();
                            let cached = cache.controller(&spec).unwrap();
                            assert_eq!(exact(&cached), exact(&fresh), "{spec:?}");
                            // Twice: the second comes from the cache.
                            assert_eq!(exact(&cache.controller(&spec).unwrap()), exact(&fresh));
                            asked += 1;
                        }
                    }
                }
            }
        }
        // One entry per (device, period, compensator) and kind, three for VC (one per wall).
        let configurations = devices.len() * periods.len() * compensators.len();
        let kinds = ControllerKind::ALL.len();
        assert_eq!(asked, kinds * configurations * walls.len());
        assert_eq!(cache.len(), (kinds - 1 + walls.len()) * configurations);
    }

    #[test]
    fn a_bad_spec_is_an_error_and_is_not_cached() {
        let mut cache = ControllerCache::new();
        let spec = ControllerSpec {
            force_limit_n: -1.0,
            ..ControllerSpec::paper(ControllerKind::C3)
        };
        let e = cache.controller(&spec).unwrap_err();
        assert_eq!(e.field, "force_limit_n");
        assert!(cache.is_empty());
    }
}
