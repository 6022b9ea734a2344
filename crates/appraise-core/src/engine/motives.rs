//! Motives in one tick: top-down in hierarchy order, engage,
//! release, update unless inhibited, then winner-takes-all.

use super::cond::{self, Env, Own};
use super::why::{Listener, MotiveWhy};
use super::{Agent, Event, MotiveReport, MotiveState, Slot, Tick};
use crate::model::Cond;
use crate::model::{Change, Model, Motive, MotiveId, Tabled};

/// Step every motive; return the winner (the highest active motive). A
/// listening `why` hears the truth of every condition: all are evaluated
/// up front then, and the step decides on those very values.
#[inline(never)]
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
    // Motive i's bit of the mask: 0 past the 64th (the resolver allows no more).
    let mut bit = 1u64;
    let Agent {
        motives: states, holds, ..
    } = agent;
    for (i, (m, (st, report))) in model
        .motives
        .iter()
        .zip(states.iter_mut().zip(out.motives.iter_mut()))
        .enumerate()
    {
        let inhibited = active_mask != 0;
        if let Some(channel) = m.once_per {
            if let Some(Slot::Id(h)) = slots.get(channel.index()) {
                if st.partner != Some(*h) {
                    st.partner = Some(*h);
                    st.done = false;
                }
            }
        }
        let own = || Own {
            s: if st.engaged { st.s } else { f64::NAN },
            max: m.max,
            min: m.min,
        };
        let event = match &m.tabled {
            // The fast path: every condition is terms over the atom mask,
            // evaluated only when its value is needed.
            Some(tabled) if !L::ON => {
                // An idle motive's own bits are 0 (its S is NaN to them).
                let mask = if tabled.own && st.engaged {
                    cond::with_own(atoms, own())
                } else {
                    atoms
                };
                let [triggering, satisfying, dissatisfying, release] = &tabled.conds;
                if tabled.timed != 0 {
                    let held = held(tabled, mask, holds, t);
                    let value = |k: usize, terms: &crate::model::cond::Terms| {
                        if tabled.timed >> k & 1 == 1 {
                            held >> k & 1 == 1
                        } else {
                            terms.eval(mask)
                        }
                    };
                    decide(m, st, inhibited, out.dt, |which| match which {
                        Which::Triggering => value(Tabled::TRIGGERING, triggering),
                        Which::Satisfying => value(Tabled::SATISFYING, satisfying),
                        Which::Dissatisfying => value(Tabled::DISSATISFYING, dissatisfying),
                        Which::Release if tabled.implicit_release => !value(Tabled::TRIGGERING, triggering),
                        Which::Release => value(Tabled::RELEASE, release),
                    })
                } else {
                    decide(m, st, inhibited, out.dt, |which| match which {
                        Which::Triggering => triggering.eval(mask),
                        Which::Satisfying => satisfying.eval(mask),
                        Which::Dissatisfying => dissatisfying.eval(mask),
                        Which::Release => release.eval(mask),
                    })
                }
            }
            _ => {
                let holds = &mut *holds;
                let own = own();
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
        active_mask |= report_on(m, st, inhibited, event, bit, report);
        bit <<= 1;
    }
    agent.active = active_mask;
    // The highest active motive is the lowest bit of the mask.
    (active_mask != 0).then(|| MotiveId(active_mask.trailing_zeros() as u16))
}

/// A motive's report after its step; `bit` if it is active (S strictly
/// between its thresholds while engaged), else 0.
#[inline(always)]
fn report_on(m: &Motive, st: &MotiveState, inhibited: bool, event: Event, bit: u64, report: &mut MotiveReport) -> u64 {
    let active = st.engaged && m.min < st.s && st.s < m.max;
    *report = MotiveReport {
        engaged: st.engaged,
        satisfaction: st.engaged.then_some(st.s),
        active,
        inhibited,
        event,
    };
    if active { bit } else { 0 }
}

/// The values of a fast-path motive's held conditions, bit k for the
/// condition at place k of [`Tabled::conds`]: they run every tick, so that
/// their timers see every frame, as the general path runs them.
fn held(tabled: &Tabled, mask: u64, holds: &mut [f64], t: f64) -> u8 {
    let mut values = 0u8;
    let mut todo = tabled.timed;
    while todo != 0 {
        let k = todo.trailing_zeros() as usize;
        todo &= todo - 1;
        if let (Some(Some((id, secs))), Some(terms)) = (tabled.timers.get(k), tabled.conds.get(k)) {
            values |= u8::from(cond::hold(holds.get_mut(id.index()), terms.eval(mask), t, *secs)) << k;
        }
    }
    values
}

/// A motive's conditions, with the defaults made explicit: no
/// `dissatisfying` always holds, no `release` is `not triggering`. The
/// discriminants are the places of the early values (`pre`) in `step`, and
/// of the conditions in [`Tabled::conds`].
#[derive(Debug, Clone, Copy)]
enum Which {
    Triggering = 0,
    Satisfying = 1,
    Dissatisfying = 2,
    Release = 3,
}

/// One motive's step: engage, release, keep while inhibited, or update S;
/// `truth` tells a condition's value, asked only when it is needed.
#[inline(always)]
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
#[inline(always)]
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
