//! The variations of a sweep and how each one is applied to the base scenario.

use crate::scenario::{ParameterValue, Scenario};

/// One run's plant parameters: tip payload `m_p` (kg), link length `L` (m), disturbance
/// amplitude `d0` (N m), bending stiffness `EI` (N m^2), stiffness-proportional damping
/// `beta_s` (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variation {
    /// Tip payload `m_p` \[kg\].
    pub payload: f64,
    /// Link length `L` \[m\].
    pub length: f64,
    /// Disturbance amplitude `d0` \[N m\].
    pub d0: f64,
    /// Bending stiffness `EI` \[N m^2\].
    pub stiffness: f64,
    /// Stiffness-proportional damping `beta_s` \[s\].
    pub damping: f64,
}

impl Variation {
    /// The base scenario with this variation's plant parameters, named `<base>#<index>`.
    pub fn apply(&self, base: &Scenario, index: usize) -> Scenario {
        let mut s = base.clone();
        s.name = format!("{}#{index}", base.name);
        let p = &mut s.plant.parameters;
        p.insert("m_p".into(), ParameterValue::Number(self.payload));
        p.insert("L".into(), ParameterValue::Number(self.length));
        p.insert("d0".into(), ParameterValue::Number(self.d0));
        p.insert("EI".into(), ParameterValue::Number(self.stiffness));
        p.insert("beta_s".into(), ParameterValue::Number(self.damping));
        s
    }
}

/// How the variations are drawn.
#[derive(Debug, Clone, PartialEq)]
pub enum VariationSet {
    /// Every combination of the listed values, payload slowest, then length, `d0`, `EI`,
    /// `beta_s` fastest.
    Grid {
        /// Tip payloads `m_p` \[kg\].
        payload: Vec<f64>,
        /// Link lengths `L` \[m\].
        length: Vec<f64>,
        /// Disturbance amplitudes `d0` \[N m\].
        d0: Vec<f64>,
        /// Bending stiffnesses `EI` \[N m^2\].
        stiffness: Vec<f64>,
        /// Stiffness-proportional dampings `beta_s` \[s\].
        damping: Vec<f64>,
    },
    /// `runs` draws, uniform in each `[min, max]`, from a seeded generator (reproducible):
    /// per run payload, length, `d0`, `EI`, `beta_s` in that order.
    MonteCarlo {
        /// The number of draws.
        runs: usize,
        /// The generator's seed: the same seed gives the same draws.
        seed: u64,
        /// `[min, max]` of the tip payload `m_p` \[kg\].
        payload: [f64; 2],
        /// `[min, max]` of the link length `L` \[m\].
        length: [f64; 2],
        /// `[min, max]` of the disturbance amplitude `d0` \[N m\].
        d0: [f64; 2],
        /// `[min, max]` of the bending stiffness `EI` \[N m^2\].
        stiffness: [f64; 2],
        /// `[min, max]` of the stiffness-proportional damping `beta_s` \[s\].
        damping: [f64; 2],
    },
}

/// SplitMix64: a small, seedable generator so that a Monte Carlo sweep is reproducible.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[range[0], range[1]]`.
    fn uniform(&mut self, range: [f64; 2]) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        range[0] + unit * (range[1] - range[0])
    }
}

/// The most runs one sweep may have (its variations times `--repeat`): the variations and one
/// summary row per run are held in memory, so a larger set is refused before anything runs
/// instead of exhausting it.
pub const MAX_RUNS: usize = 1_000_000;

/// Refuses a sweep of `runs` runs (its variations times any repetition) when that is more
/// than [`MAX_RUNS`], with its one-line message.
pub fn check_run_count(runs: u128) -> Result<(), String> {
    if runs > MAX_RUNS as u128 {
        Err(format!("sweep: {runs} runs are more than {MAX_RUNS}"))
    } else {
        Ok(())
    }
}

impl VariationSet {
    /// How many variations [`Self::variations`] makes (a grid's is the product of its lists'
    /// lengths), known before any is made, so that a set too large to hold can be refused
    /// first; saturates at `u128::MAX`.
    pub fn count(&self) -> u128 {
        match self {
            Self::Grid {
                payload,
                length,
                d0,
                stiffness,
                damping,
            } => [payload, length, d0, stiffness, damping]
                .iter()
                .fold(1u128, |n, list| n.saturating_mul(list.len() as u128)),
            Self::MonteCarlo { runs, .. } => *runs as u128,
        }
    }

    /// The variations in run order.
    pub fn variations(&self) -> Vec<Variation> {
        match self {
            Self::Grid {
                payload,
                length,
                d0,
                stiffness,
                damping,
            } => {
                let mut all = Vec::new();
                for &p in payload {
                    for &l in length {
                        for &d in d0 {
                            for &k in stiffness {
                                for &c in damping {
                                    all.push(Variation {
                                        payload: p,
                                        length: l,
                                        d0: d,
                                        stiffness: k,
                                        damping: c,
                                    });
                                }
                            }
                        }
                    }
                }
                all
            }
            Self::MonteCarlo {
                runs,
                seed,
                payload,
                length,
                d0,
                stiffness,
                damping,
            } => {
                let mut rng = SplitMix64(*seed);
                (0..*runs)
                    .map(|_| Variation {
                        payload: rng.uniform(*payload),
                        length: rng.uniform(*length),
                        d0: rng.uniform(*d0),
                        stiffness: rng.uniform(*stiffness),
                        damping: rng.uniform(*damping),
                    })
                    .collect()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_enumerates_every_combination_d0_fastest() {
        let set = VariationSet::Grid {
            payload: vec![0.0, 1.0],
            length: vec![0.22],
            d0: vec![1e-3, 2e-3, 3e-3],
            stiffness: vec![2.69],
            damping: vec![0.0],
        };
        let v = set.variations();
        assert_eq!(v.len(), 6);
        assert_eq!(v[1].d0, 2e-3);
        assert_eq!(v[3].payload, 1.0);
    }

    #[test]
    fn a_variation_sets_every_plant_parameter_it_holds() {
        let v = Variation {
            payload: 0.01,
            length: 0.23,
            d0: 2e-3,
            stiffness: 3.0,
            damping: 5e-4,
        };
        let s = v.apply(&Scenario::new("base"), 3);
        assert_eq!(s.name, "base#3");
        let p = &s.plant.parameters;
        for (name, value) in [
            ("m_p", 0.01),
            ("L", 0.23),
            ("d0", 2e-3),
            ("EI", 3.0),
            ("beta_s", 5e-4),
        ] {
            assert_eq!(p[name], ParameterValue::Number(value), "{name}");
        }
    }

    #[test]
    fn monte_carlo_is_reproducible_and_in_range() {
        let set = VariationSet::MonteCarlo {
            runs: 50,
            seed: 7,
            payload: [0.0, 0.02],
            length: [0.2, 0.25],
            d0: [1e-3, 1e-3],
            stiffness: [2.69, 2.69],
            damping: [0.0, 1e-3],
        };
        let a = set.variations();
        assert_eq!(a, set.variations());
        assert!(a.iter().all(|v| (0.0..=0.02).contains(&v.payload)
            && (0.2..=0.25).contains(&v.length)
            && v.d0 == 1e-3));
        assert_ne!(a[0].payload, a[1].payload);
    }
}
