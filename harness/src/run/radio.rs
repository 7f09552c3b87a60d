//! The command radio of section 5.1: commands reach each submarine over a 72 MHz link that
//! works to a depth of about 3 m. Once per control period each vehicle's link is up or down:
//! down when the vehicle is deeper than `max_depth`, or when that period's dropout draw
//! fails. What the boat does while the link is down is [`super::submarine`]'s business.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::scenario::RadioSettings;

/// Stream offset of the radio's random draws: vehicle k draws from stream `STREAM + k` of
/// the scenario seed, apart from the motion capture's streams 0..n, so adding `[radio]`
/// changes no other draw.
const STREAM: u64 = 0x7261_6469_6f00; // "radio\0"

/// Every vehicle's link state and loss count.
pub struct RadioLink {
    settings: RadioSettings,
    rngs: Vec<ChaCha8Rng>,
    up: Vec<bool>,
    loss_periods: Vec<u64>,
}

impl RadioLink {
    /// The links of `n` vehicles, all up before the first period.
    pub fn new(settings: RadioSettings, n: usize, seed: u64) -> Self {
        let rngs = (0..n)
            .map(|k| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                rng.set_stream(STREAM + k as u64);
                rng
            })
            .collect();
        Self {
            settings,
            rngs,
            up: vec![true; n],
            loss_periods: vec![0; n],
        }
    }

    /// Decide vehicle `k`'s link for this control period at depth `depth`, m (positive
    /// down). One draw per call whatever the depth, so the random sequence does not depend
    /// on the trajectory. Returns whether the link is up.
    pub fn period(&mut self, k: usize, depth: f64) -> bool {
        let dropped = self.rngs[k].random::<f64>() < self.settings.dropout_probability;
        let too_deep = self.settings.max_depth.is_some_and(|d| depth > d);
        let up = !(dropped || too_deep);
        if !up {
            self.loss_periods[k] += 1;
        }
        self.up[k] = up;
        up
    }

    /// Whether vehicle `k`'s link was up in the current period.
    pub fn is_up(&self, k: usize) -> bool {
        self.up[k]
    }

    /// Per vehicle, the control periods with the link down so far.
    pub fn loss_periods(&self) -> &[u64] {
        &self.loss_periods
    }
}
