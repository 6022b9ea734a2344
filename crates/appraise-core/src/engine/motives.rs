//! Motives in one tick: top-down in hierarchy order, engage,
//! release, update unless inhibited, then winner-takes-all.

use super::cond::{self, Env, Own};
use super::why::{Listener, MotiveWhy};
use super::{Agent, Event, MotiveReport, MotiveState, Slot, Tick};
use crate::model::Cond;
use crate::model::{Change, Model, Motive, MotiveId};

/// Step every motive; return the winner (the highest active motive). A
/// listening `why` hears the truth of every condition: all are evaluated
/// up front then, and the step decides on those very values.
pub(super) fn step<L: Listener>(
    model: &Model,
    agent: &mut Agent,
    slots: &[Slot],
    t: f64,
    out: &mut Tick,
    why: &mut L,
) -> Option<MotiveId> {
    let env = Env {
        slots,
        zone: out.zone,
        t,
        prev_active: agent.active,
    };
    let atoms = cond::atoms(&model.program, &env);
    let mut active_mask = 0u64;
    let mut winner = None;
    for (i, (m, st)) in model.motives.iter().zip(agent.motives.iter_mut()).enumerate() {
        if let Some(Slot::Id(h)) = m.once_per.and_then(|c| slots.get(c.index())) {
            if st.partner != Some(*h) {
                st.partner = Some(*h);
                st.done = false;
            }
        }
        let own = Own {
            s: if st.engaged { st.s } else { f64::NAN },
            max: m.max,
            min: m.min,
        };
        let inhibited = active_mask != 0;
        let event = match &m.tabled {
            // The fast path: every condition is a lookup in the atom mask,
            // evaluated only when its value is needed.
            Some(tables) if !L::ON => {
                let mask = if tables.own { cond::with_own(atoms, own) } else { atoms };
                decide(m, st, inhibited, out.dt, |which| {
                    match which {
                        Which::Triggering => tables.triggering,
                        Which::Satisfying => tables.satisfying,
                        Which::Dissatisfying => tables.dissatisfying,
                        Which::Release => tables.release,
                    }
                    .eval(mask)
                })
            }
            _ => {
                let holds = &mut agent.holds;
                let mask = cond::with_own(atoms, own);
                let mut eval = |c: &Cond| cond::eval_masked(&model.program, c, mask, &env, own, holds);
                // Conditions with hold timers run every tick, so that the
                // timers see every frame; the others run only when their
                // value is needed. A listener needs every value: those
                // without timers are pure, so evaluating them early gives
                // what the lazy evaluation would.
                let mut early = |c: &Cond| (c.has_holds || L::ON).then(|| eval(c));
                let pre = [
                    early(&m.triggering),
                    early(&m.satisfying),
                    m.dissatisfying.as_ref().and_then(&mut early),
                    m.release.as_ref().and_then(&mut early),
                ];
                if L::ON {
                    let [triggering, satisfying, dissatisfying, release] = pre;
                    why.motive(
                        i,
                        MotiveWhy {
                            s_before: None,
                            triggering: triggering.unwrap_or(false),
                            satisfying: satisfying.unwrap_or(false),
                            dissatisfying,
                            release,
                        },
                    );
                }
                let mut value =
                    |c: &Cond, which: Which| pre.get(which as usize).copied().flatten().unwrap_or_else(|| eval(c));
                decide(m, st, inhibited, out.dt, |which| match which {
                    Which::Triggering => value(&m.triggering, which),
                    Which::Satisfying => value(&m.satisfying, which),
                    Which::Dissatisfying => m.dissatisfying.as_ref().is_none_or(|d| value(d, which)),
                    Which::Release => match &m.release {
                        Some(r) => value(r, which),
                        None => !value(&m.triggering, Which::Triggering),
                    },
                })
            }
        };
        let active = st.engaged && m.min < st.s && st.s < m.max;
        if active {
            active_mask |= 1u64.checked_shl(i as u32).unwrap_or(0);
            winner = winner.or(Some(MotiveId(i as u16)));
        }
        if let Some(r) = out.motives.get_mut(i) {
            *r = MotiveReport {
                engaged: st.engaged,
                satisfaction: st.engaged.then_some(st.s),
                active,
                inhibited,
                event,
            };
        }
    }
    agent.active = active_mask;
    winner
}

/// A motive's conditions, with the defaults made explicit: no
/// `dissatisfying` always holds, no `release` is `not triggering`. The
/// discriminants are the places of the early values (`pre`) in `step`.
#[derive(Debug, Clone, Copy)]
enum Which {
    Triggering = 0,
    Satisfying = 1,
    Dissatisfying = 2,
    Release = 3,
}

/// One motive's step: engage, release, keep while inhibited, or update S;
/// `truth` tells a condition's value, asked only when it is needed.
fn decide(m: &Motive, st: &mut MotiveState, inhibited: bool, dt: f64, mut truth: impl FnMut(Which) -> bool) -> Event {
    if !st.engaged {
        if !truth(Which::Triggering) {
            Event::None
        } else if st.done {
            Event::Blocked
        } else {
            st.engaged = true;
            st.s = m.initial;
            Event::Engaged
        }
    } else if truth(Which::Release) {
        st.engaged = false;
        Event::Released
    } else if inhibited {
        Event::Inhibited
    } else {
        let satisfying = truth(Which::Satisfying);
        let dissatisfying = !satisfying && truth(Which::Dissatisfying);
        let event = update(m, &mut st.s, satisfying, dissatisfying, dt);
        if m.once_per.is_some() && st.s >= m.max {
            st.engaged = false;
            st.done = true;
            Event::Completed
        } else {
            event
        }
    }
}

/// Apply the satisfying or dissatisfying change to S and clamp it.
fn update(m: &Motive, s: &mut f64, satisfying: bool, dissatisfying: bool, dt: f64) -> Event {
    let (change, event) = if satisfying {
        (m.on_satisfy, Event::Satisfying)
    } else if dissatisfying {
        (m.on_dissatisfy, Event::Dissatisfying)
    } else {
        return Event::Steady;
    };
    *s = match change {
        Change::Step(x) => *s + x,
        Change::Rate(r) => *s + r * dt,
        Change::Set(x) => x,
    }
    .clamp(-1.0, 1.0);
    event
}
