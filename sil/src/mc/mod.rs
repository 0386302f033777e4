//! Monte-Carlo campaigns (`sil mc`): dispersed copies of a base [`FlightSetup`] flown in
//! parallel, shardable over a batch scheduler, merged, summarised and plotted.
//!
//! - [`disperse`]: the dispersion groups (`aero`, `cp`, `wind`, ...), their uniform ranges and
//!   how a run's draws are applied to its copy of the base setup.
//! - [`runner`]: the campaign runner (std threads pulling run indices from a shared counter,
//!   stop flag for Ctrl-C, one row per run, harness failures recorded, never fatal).
//! - [`output`]: `runs.csv`, `tracks.csv`, `summary.json`, `campaign.json`, the human
//!   summary, shard merge.
//! - [`plots`]: the paper's Fig. 11/12 panels and success versus dispersed parameter.
//! - [`base`]: the base a campaign disperses: the built-in scenario or a scenario file (with
//!   `--set` overrides and its `[dispersions]` table), in the `default` mode (this project's
//!   design) or the `paper` mode (the paper's guidance and control choices).
//! - [`cli`]: the `sil mc` command.
//!
//! ## Seeding
//! Run `k` of a campaign with master seed `S` uses the seed [`run_seed`]`(S, k)` (SplitMix64
//! over the pair) for its dispersion draws and as the flight's `sim.seed`. Nothing else
//! enters a run, so the per-run results do not depend on `--jobs`, on the shard, or on the
//! order in which runs finish; only the `wall_` columns (host timing) may differ.
//!
//! ## Library use
//! ```no_run
//! use std::sync::Arc;
//! use sil::mc::{self, CampaignSpec, disperse::Group, runner};
//! let base = Arc::new(mc::base::default_setup().unwrap());
//! let spec = CampaignSpec::new(20, 7, vec![Group::Aero], "default", &base);
//! let result = runner::run(&spec, base, runner::fly_scvx(), 2, mc::Shard::ALL, None, &mut |_| {});
//! let summary = mc::output::Summary::compute(&spec, &result.rows, result.wall_s, 2);
//! println!("{}", summary.human());
//! ```

pub mod base;
pub mod cli;
pub mod disperse;
pub mod output;
pub mod plots;
pub mod runner;

use serde::{Deserialize, Serialize};

use crate::flight::FlightSetup;
use disperse::{DispersionConfig, Group};
use fsw::replay::{FNV1A_OFFSET, fnv1a};

/// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of run `k` of a campaign with master seed `master`: a function of the pair only.
pub fn run_seed(master: u64, k: u64) -> u64 {
    splitmix64(splitmix64(master) ^ splitmix64(k ^ 0x6D63_5F72_756E)) // "mc_run"
}

/// A slice of a campaign: run `k` belongs to shard `index` of `count` when
/// `k % count == index` (round robin, so shards get similar mixes of runs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0..count`.
    pub index: u64,
    /// Number of shards, >= 1.
    pub count: u64,
}

impl Shard {
    /// The whole campaign.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `i/n` with `0 <= i < n`.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("--shard `{s}`: expected i/n, e.g. 0/4"))?;
        let index: u64 = i
            .trim()
            .parse()
            .map_err(|e| format!("--shard `{s}`: shard index `{i}`: {e}"))?;
        let count: u64 = n
            .trim()
            .parse()
            .map_err(|e| format!("--shard `{s}`: shard count `{n}`: {e}"))?;
        if count == 0 {
            return Err(format!("--shard `{s}`: the shard count must be >= 1"));
        }
        if index >= count {
            return Err(format!(
                "--shard `{s}`: the index must be in 0..{count} (0-based; with Slurm use --array=0-{})",
                count - 1
            ));
        }
        Ok(Shard { index, count })
    }

    /// Whether run `k` is in this shard.
    pub fn contains(&self, k: u64) -> bool {
        k % self.count == self.index
    }
}

/// What a campaign is: everything that decides its per-run results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSpec {
    /// Number of runs of the whole campaign (all shards).
    pub runs: u64,
    /// Master seed.
    pub seed: u64,
    /// Dispersed groups, in the fixed order.
    pub groups: Vec<Group>,
    /// Dispersion ranges.
    pub dispersions: DispersionConfig,
    /// Name of the base setup (`default`, `paper`, or a scenario file).
    pub base: String,
    /// Hash of the base setup (hex), to refuse merging or replaying against another base.
    pub base_fingerprint: String,
}

impl CampaignSpec {
    /// A campaign over `base` with the default dispersion ranges.
    pub fn new(
        runs: u64,
        seed: u64,
        groups: Vec<Group>,
        base_name: &str,
        base: &FlightSetup,
    ) -> Self {
        Self {
            runs,
            seed,
            groups,
            dispersions: DispersionConfig::default(),
            base: base_name.to_string(),
            base_fingerprint: fingerprint(base),
        }
    }

    /// The dispersed copy of the base for run `k`, its seed and its drawn values.
    pub fn setup_for_run(&self, base: &FlightSetup, k: u64) -> (FlightSetup, u64, Vec<f64>) {
        let seed = run_seed(self.seed, k);
        let mut setup = base.clone();
        setup.name = format!("{}#{k}", base.name);
        setup.sim.seed = seed;
        let values = disperse::apply(&mut setup, &self.groups, &self.dispersions, seed);
        (setup, seed, values)
    }

    /// The dispersed-value column names.
    pub fn columns(&self) -> Vec<&'static str> {
        disperse::columns(&self.groups)
    }
}

/// [`fingerprint`] of the base setup together with the planner's build-time settings, whether
/// each run's forecast is loaded from its own wind, and the solver (what the CLI records: a
/// scenario's `[guidance]` table changes the flights too).
pub fn fingerprint_of(base: &base::Base) -> String {
    let mut h = fnv1a(FNV1A_OFFSET, fingerprint(&base.setup).as_bytes());
    h = fnv1a(h, format!("{:?}", base.guidance).as_bytes());
    h = fnv1a(
        h,
        if base.wind_forecast {
            b"forecast"
        } else {
            b"fixed"
        },
    );
    h = fnv1a(h, format!("{:?}", base.solver).as_bytes());
    format!("{h:016x}")
}

/// FNV-1a hash (hex) of the base setup's debug form (every field, floats in shortest
/// round-trip form), and the aero database's name and metadata (not its tables).
pub fn fingerprint(base: &FlightSetup) -> String {
    let mut b = base.clone();
    b.database = None;
    let text = format!("{b:?}");
    let mut h = fnv1a(FNV1A_OFFSET, text.as_bytes());
    if let Some(db) = &base.database {
        h = fnv1a(h, format!("{}{:?}", db.name, db.metadata).as_bytes());
    }
    format!("{h:016x}")
}
