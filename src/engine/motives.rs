//! Motives in one tick: top-down in hierarchy order, engage,
//! release, update unless inhibited, then winner-takes-all.

use super::cond::{self, Env, Own};
use super::why::{Listener, MotiveWhy};
use super::{Agent, Event, MotiveReport, Slot, Tick};
use crate::model::Cond;
use crate::model::{Change, Model, Motive, MotiveId};

/// Step every motive; return the winner (the highest active motive). A
/// listening `why` hears the truth of every condition: all are evaluated
/// up front then, and the step decides on those very values.
pub fn step<L: Listener>(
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
        let own = Own {
            s: if st.engaged { st.s } else { f64::NAN },
            max: m.max,
            min: m.min,
        };
        let holds = &mut agent.holds;
        let mask = cond::with_own(atoms, own);
        let mut eval = |c: &Cond| cond::eval_masked(&model.program, c, mask, &env, own, holds);
        // Conditions with hold timers run every tick, so that the timers see
        // every frame; the others run only when their value is needed.
        // (`m.holds` is empty for most motives: then nothing runs early.)
        // A listener needs every value: those without timers are pure, so
        // evaluating them early gives what the lazy evaluation would.
        let (pre_trig, pre_sat, pre_dis, pre_rel) = if m.holds.is_empty() && !L::ON {
            (None, None, None, None)
        } else {
            let mut early = |c: &Cond| (c.has_holds || L::ON).then(|| eval(c));
            (
                early(&m.triggering),
                early(&m.satisfying),
                m.dissatisfying.as_ref().and_then(&mut early),
                m.release.as_ref().and_then(&mut early),
            )
        };
        if L::ON {
            why.motive(
                i,
                MotiveWhy {
                    s_before: None,
                    triggering: pre_trig.unwrap_or(false),
                    satisfying: pre_sat.unwrap_or(false),
                    dissatisfying: pre_dis,
                    release: pre_rel,
                },
            );
        }
        let mut value = |c: &Cond, pre: Option<bool>| pre.unwrap_or_else(|| eval(c));
        if let Some(Slot::Id(h)) = m.once_per.and_then(|c| slots.get(c.index())) {
            if st.partner != Some(*h) {
                st.partner = Some(*h);
                st.done = false;
            }
        }
        let inhibited = active_mask != 0;
        let was_engaged = st.engaged;
        let mut event = Event::None;
        if !was_engaged {
            if value(&m.triggering, pre_trig) {
                if st.done {
                    event = Event::Blocked;
                } else {
                    st.engaged = true;
                    st.s = m.initial;
                    event = Event::Engaged;
                }
            }
        } else if match &m.release {
            Some(r) => value(r, pre_rel),
            None => !value(&m.triggering, pre_trig),
        } {
            st.engaged = false;
            event = Event::Released;
        } else if inhibited {
            event = Event::Inhibited;
        } else {
            let satisfying = value(&m.satisfying, pre_sat);
            let dissatisfying = match &m.dissatisfying {
                Some(d) if !satisfying => Some(value(d, pre_dis)),
                Some(_) => Some(false),
                None => None,
            };
            event = update(m, &mut st.s, satisfying, dissatisfying, out.dt);
            if m.once_per.is_some() && st.s >= m.max {
                st.engaged = false;
                st.done = true;
                event = Event::Completed;
            }
        }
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

/// Apply the satisfying or dissatisfying change to S and clamp it.
fn update(m: &Motive, s: &mut f64, satisfying: bool, dissatisfying: Option<bool>, dt: f64) -> Event {
    let (change, event) = if satisfying {
        (m.on_satisfy, Event::Satisfying)
    } else if dissatisfying.unwrap_or(true) {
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
