//! What the master does at a communication point, as a list of ops, and the order of the
//! components it follows.

use super::build::Link;
use super::{BuildError, Component, SimError, TIME_EPS};

/// One thing the master does at a communication point. The connection values live in
/// `System::buf`, one slot per connection, the slots a `Get` fills side by side.
pub enum Op {
    /// outputs `vrs` of `comp` into `buf[at..at + vrs.len()]`, each then converted into its
    /// input's unit by `scale` (gain, bias; empty when no connection needs it)
    Get { comp: usize, vrs: Vec<u32>, at: usize, scale: Vec<(f64, f64)> },
    /// inputs `vrs` of `comp` from `buf[at..at + vrs.len()]`
    Set { comp: usize, vrs: Vec<u32>, at: usize },
    /// time events of a Model Exchange `comp` due at t (not during initialisation)
    Events { comp: usize },
    /// `comp` from t to t + h
    Advance { comp: usize },
}

/// The exchange and step ops of a system, and the buffer slot of each connection: the
/// connections into one component from one source get neighbouring slots, read by one `Get`,
/// and all the connections into one component a run of slots, which one `Set` passes to the
/// FMU as it is (an input has one connection, so the order within a set is free).
pub fn schedule(comps: &[Component], order: &[usize], links: &[Link], jacobi: bool) -> (Vec<Op>, Vec<Op>, Vec<usize>) {
    let mut slot = vec![0; links.len()];
    let (mut gets, mut sets) = (vec![], vec![]);
    let mut next = 0;
    for &dest in order {
        let into: Vec<usize> = (0..links.len()).filter(|&i| links[i].to == dest).collect();
        let mut sources = vec![];
        for &i in &into {
            if !sources.contains(&links[i].from) {
                sources.push(links[i].from);
            }
        }
        let (mut dest_gets, mut set_vrs, first) = (vec![], vec![], next);
        for si in sources {
            let group: Vec<usize> = into.iter().copied().filter(|&i| links[i].from == si).collect();
            for (j, &i) in group.iter().enumerate() {
                slot[i] = next + j;
                set_vrs.push(links[i].to_vr);
            }
            let scale: Vec<(f64, f64)> = group.iter().map(|&i| links[i].scale.unwrap_or((1.0, 0.0))).collect();
            let scale = if group.iter().any(|&i| links[i].scale.is_some()) { scale } else { vec![] };
            dest_gets.push(Op::Get { comp: si, vrs: group.iter().map(|&i| links[i].from_vr).collect(), at: next, scale });
            next += group.len();
        }
        let set = (!into.is_empty()).then_some(Op::Set { comp: dest, vrs: set_vrs, at: first });
        gets.push(dest_gets);
        sets.push(set);
    }
    let advances = (0..comps.len()).map(|comp| Op::Advance { comp });
    if jacobi {
        let step = sets.into_iter().flatten().chain(advances).chain(gets.into_iter().flatten()).collect();
        return (vec![], step, slot);
    }
    let mut exchange = vec![];
    for ((dest_gets, set), &dest) in gets.into_iter().zip(sets).zip(order) {
        exchange.extend(dest_gets);
        exchange.extend(set);
        if comps[dest].me.is_some() {
            exchange.push(Op::Events { comp: dest });
        }
    }
    (exchange, advances.collect(), slot)
}

/// Carries out `ops` at t (components marked in `skip` neither read nor advanced; no events
/// during initialisation). True when a component asked to end the simulation.
pub fn perform(
    ops: &[Op],
    comps: &mut [Component],
    buf: &mut [f64],
    skip: Option<&[bool]>,
    t: f64,
    h: f64,
    init: bool,
) -> Result<bool, SimError> {
    let mut ended = false;
    let skipped = |c: usize| skip.is_some_and(|s| s[c]);
    for op in ops {
        match op {
            Op::Get { comp, vrs, at, scale } => {
                if !skipped(*comp) {
                    let slots = &mut buf[*at..*at + vrs.len()];
                    comps[*comp].slave.get_real(vrs, slots)?;
                    for (x, (g, b)) in slots.iter_mut().zip(scale) {
                        *x = *g * *x + *b;
                    }
                }
            }
            Op::Set { comp, vrs, at } => {
                let values = &buf[*at..*at + vrs.len()];
                if let Err(refused) = comps[*comp].slave.set_real(vrs, values) {
                    // a value that is not a number is its source's fault, not the refusing input's
                    return Err(match values.iter().position(|v| !v.is_finite()) {
                        Some(i) => {
                            SimError::NotFinite { slot: *at + i, from: String::new(), to: String::new(), value: values[i], t, refused }
                        }
                        None => refused.into(),
                    });
                }
            }
            Op::Events { comp } => {
                let c = &mut comps[*comp];
                if let Some(m) = c.me.as_mut().filter(|_| !init) {
                    m.at_point(c.slave.as_mut(), &c.name, t)?;
                    c.terminated |= m.terminated;
                    ended |= m.terminated;
                }
            }
            Op::Advance { comp } => {
                let c = &mut comps[*comp];
                match c.me.as_mut() {
                    None if skipped(*comp) => {}
                    None => {
                        let r = c.slave.do_step(t, h)?;
                        if r.terminate {
                            c.terminated = true;
                            ended = true;
                            // an FMU that stopped short of t + h has no values for it
                            c.short |= r.last_time < t + h - TIME_EPS;
                        }
                    }
                    Some(m) => {
                        m.integrate(c.slave.as_mut(), &c.name, t, t + h)?;
                        c.terminated |= m.terminated;
                        ended |= m.terminated;
                    }
                }
            }
        }
    }
    Ok(ended)
}

/// Topological order of the direct-feedthrough graph (ties: the system file's order);
/// `feeds(link)` says whether a link's source output depends directly on its inputs.
pub fn step_order(comps: &[Component], links: &[Link], feeds: impl Fn(&Link) -> bool) -> Result<Vec<usize>, BuildError> {
    let n = comps.len();
    let mut indeg = vec![0; n];
    let mut edges = vec![vec![]; n];
    for l in links.iter().filter(|l| feeds(l)) {
        if l.from == l.to {
            let why = format!(
                "component '{}' feeds an output that depends on its own inputs back to itself: an algebraic loop",
                comps[l.from].name
            );
            return Err(BuildError::Loop(why));
        }
        if !edges[l.from].contains(&l.to) {
            edges[l.from].push(l.to);
            indeg[l.to] += 1;
        }
    }
    let mut order = vec![];
    let mut done = vec![false; n];
    while order.len() < n {
        let Some(next) = (0..n).find(|&i| !done[i] && indeg[i] == 0) else {
            let left: Vec<&str> = (0..n).filter(|&i| !done[i]).map(|i| comps[i].name.as_str()).collect();
            return Err(BuildError::Loop(format!(
                "algebraic loop: the outputs of {} depend directly on each other's inputs; break it with a component without direct feedthrough",
                left.join(", ")
            )));
        };
        done[next] = true;
        order.push(next);
        for &d in &edges[next] {
            indeg[d] -= 1;
        }
    }
    Ok(order)
}
