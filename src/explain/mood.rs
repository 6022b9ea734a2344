//! What set the mood: since when it has been on its side (negative,
//! positive or neutral, by the profile's threshold) and how that time was
//! spent, in seconds per emotion, winning motive and zone, followed line
//! by line. The mood moves toward the emotions it is pulled by, so the
//! emotions of that stretch and what caused them are what set it.

use serde::Serialize;

use super::Moment;

/// The mood's side and the stretch of time it has been on it.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct MoodSince {
    /// `negative`, `positive` or `neutral`.
    pub side: &'static str,
    /// When it came to this side (or the first tick read), seconds.
    pub since: f64,
    /// The last line's time.
    #[serde(skip)]
    pub last_t: f64,
    /// Seconds spent in each emotion since then, most first once told.
    pub emotions: Vec<(String, f64)>,
    /// Seconds each motive won (`nothing` when none did).
    pub winners: Vec<(String, f64)>,
    /// Seconds in each zone.
    pub zones: Vec<(String, f64)>,
}

impl MoodSince {
    /// Follow one moment with a mood; `threshold` sets the sides.
    pub fn follow<M>(this: &mut Option<MoodSince>, line: &Moment<'_, M>, threshold: f64) {
        let Some(valence) = line.mood else { return };
        let side = if valence < -threshold {
            "negative"
        } else if valence > threshold {
            "positive"
        } else {
            "neutral"
        };
        let m = match this {
            Some(m) if m.side == side => m,
            _ => this.insert(MoodSince {
                side,
                since: line.t,
                last_t: line.t,
                ..MoodSince::default()
            }),
        };
        let dt = (line.t - m.last_t).max(0.0);
        m.last_t = line.t;
        add(&mut m.emotions, line.emotion, dt);
        add(&mut m.winners, line.winner.unwrap_or("nothing"), dt);
        add(&mut m.zones, line.zone, dt);
    }

    /// The tallies, longest first.
    pub fn sorted(mut self) -> MoodSince {
        for list in [&mut self.emotions, &mut self.winners, &mut self.zones] {
            list.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
            list.retain(|(_, s)| *s > 0.0);
        }
        self
    }
}

fn add(list: &mut Vec<(String, f64)>, name: &str, dt: f64) {
    match list.iter_mut().find(|(n, _)| n == name) {
        Some((_, s)) => *s += dt,
        None => list.push((name.to_string(), dt)),
    }
}
