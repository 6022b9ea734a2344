//! Arousal (Algorithm 1, or the weighted form) and valence (Algorithm 2).

use super::why::Listener;
use super::{Agent, ArousalEvent, Slot, Tick};
use crate::model::{ChannelId, Combine, Decay, DecayWhen, IntensityForm, Model};

/// Combine the stimulus channels' intensities, weight them by zone (or the
/// weighted form), then set or decay arousal.
#[inline(always)]
pub(super) fn arousal<L: Listener>(
    model: &Model,
    agent: &mut Agent,
    slots: &[Slot],
    dt: f64,
    out: &mut Tick,
    why: &mut L,
) {
    let a = &model.arousal;
    let (stimulus, source) = stimulus(model, slots);
    why.stimulus(slots, source);
    let zone = a.zones.get(out.zone.index());
    let (stimulus_weight, zone_weight, zone_intensity) = zone.map_or((0.0, 0.0, 0.0), |z| {
        (z.stimulus_weight, z.zone_weight, z.zone_intensity)
    });
    let intensity = match a.form {
        IntensityForm::Zones => stimulus_weight * stimulus + zone_weight * zone_intensity,
        IntensityForm::Weighted { face, rf, pr, sm } => {
            let seen = matches!(slots.get(face.index()), Some(Slot::Bool(true)));
            rf * f64::from(u8::from(seen)) + pr * zone_intensity + sm * stimulus
        }
    };
    let decays = match a.decay_when {
        DecayWhen::Unchanged => (intensity - agent.intensity).abs() <= a.epsilon,
        DecayWhen::Zero => intensity.abs() <= a.epsilon,
    };
    if decays {
        let step = match a.decay {
            Decay::PerTick(step) => step,
            Decay::PerSecond(rate) => rate * dt,
        };
        // A mood speeds or slows the decay (the last tick's mood).
        agent.arousal -= match &model.mood {
            Some(m) if m.decay_bias != 0.0 => step * (1.0 + m.decay_bias * agent.mood.0).max(0.0),
            _ => step,
        };
        out.arousal_event = ArousalEvent::Decayed;
    } else {
        agent.arousal = a.weight * intensity;
        out.arousal_event = ArousalEvent::Set;
    }
    agent.arousal = agent.arousal.clamp(-1.0, 1.0);
    agent.intensity = intensity;
    out.stimulus = stimulus;
    out.stimulus_source = source.map(|(c, _)| c);
    out.intensity = intensity;
    out.arousal = agent.arousal;
}

/// The stimulus intensity s of a frame: the recognised percepts' table
/// intensities, combined by max, sum (clamped to 1) or mean; 0 with none.
/// Also the channel whose percept was the strongest (the first of equals),
/// with its intensity.
#[inline(always)]
pub(super) fn stimulus(model: &Model, slots: &[Slot]) -> (f64, Option<(ChannelId, f64)>) {
    let mut count = 0u32;
    let mut acc = 0.0f64;
    let mut strongest: Option<(ChannelId, f64)> = None;
    for stimulus in &model.arousal.stimuli {
        let c = stimulus.channel;
        let Some(Slot::Symbol(i)) = slots.get(c.index()) else {
            continue;
        };
        let Some(x) = stimulus.intensity.get(usize::from(*i)) else {
            continue;
        };
        count += 1;
        if strongest.is_none_or(|(_, best)| *x > best) {
            strongest = Some((c, *x));
        }
        acc = match model.arousal.combine {
            Combine::Max => acc.max(*x),
            Combine::Sum | Combine::Mean => acc + x,
        };
    }
    let s = match model.arousal.combine {
        Combine::Max => acc,
        Combine::Sum => acc.min(1.0),
        Combine::Mean if count > 0 => acc / f64::from(count),
        Combine::Mean => 0.0,
    };
    (s, strongest)
}

/// Algorithm 2: move V toward the target S by at most `weight`, clamp.
pub(super) fn valence_step(v: f64, target: f64, weight: f64) -> f64 {
    let step = (target - v).abs().min(weight);
    let v = if target >= v { v + step } else { v - step };
    v.clamp(-1.0, 1.0)
}
