//! Recorded outputs of the input-free components (see the module documentation of
//! `algorithm`).

use super::System;

#[derive(Default)]
pub struct Replay {
    /// the components replayed
    pub sources: Vec<bool>,
    /// connection slots they feed, in recording order
    pub conns: Vec<usize>,
    /// `conns.len()` values per communication point
    pub table: Vec<f64>,
    /// (step bits, samples) of a complete recording
    pub valid: Option<(u64, usize)>,
}

/// The components to replay and the slots of the connections they feed: Co-Simulation, no
/// connected input, no signal reads it and no parameter is set on it.
pub fn plan(sys: &System) -> Replay {
    let sources: Vec<bool> = (0..sys.comps.len())
        .map(|ci| sys.replay_allowed && sys.comps[ci].me.is_none() && !sys.pinned[ci] && !sys.links.iter().any(|l| l.to == ci))
        .collect();
    let conns = (0..sys.links.len()).filter(|&i| sources[sys.links[i].from]).map(|i| sys.slot[i]).collect();
    Replay { sources, conns, ..Default::default() }
}
