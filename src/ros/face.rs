//! What the robot's face shows, made steady for the people who see it: the
//! published expression holds for at least the mapping's `[output] hold`
//! before another replaces it, and is `neutral` while the emotion's
//! intensity is below `[output] neutral_below` (a weak emotion is no face
//! to make). Times are the tick's, so the published face is as
//! deterministic as the trace.

/// The expression shown, and since when.
#[derive(Debug, Clone)]
pub struct Steady {
    hold_s: f64,
    neutral_below: f64,
    shown: Option<(String, f64)>,
}

/// The expression of a weak emotion.
pub const NEUTRAL: &str = "neutral";

impl Steady {
    /// Nothing shown yet.
    pub fn new(hold_s: f64, neutral_below: f64) -> Self {
        Steady {
            hold_s,
            neutral_below,
            shown: None,
        }
    }

    /// New settings (a reloaded mapping); what is shown stays.
    pub fn set(&mut self, hold_s: f64, neutral_below: f64) {
        self.hold_s = hold_s;
        self.neutral_below = neutral_below;
    }

    /// The expression to publish at tick time `t` (seconds) for the
    /// emotion's `expression` at `intensity`.
    pub fn show(&mut self, expression: &str, intensity: f64, t: f64) -> &str {
        let wanted = if intensity < self.neutral_below {
            NEUTRAL
        } else {
            expression
        };
        let keep = match &self.shown {
            Some((now, since)) => now == wanted || t - since < self.hold_s,
            None => false,
        };
        if !keep {
            self.shown = Some((wanted.to_string(), t));
        }
        self.shown.as_ref().map_or(NEUTRAL, |(e, _)| e.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A face that would flicker every tick changes at most once per hold.
    #[test]
    fn an_expression_holds_its_time() {
        let mut face = Steady::new(1.0, 0.25);
        let mut changes = 0;
        let mut last = String::new();
        for i in 0..100 {
            let t = f64::from(i) * 0.1;
            let e = if i % 2 == 0 { "scared" } else { "annoyed" };
            let shown = face.show(e, 0.8, t).to_string();
            if shown != last {
                changes += 1;
                last = shown;
            }
        }
        // 10 s at one change a second at most (the first included).
        assert!(changes <= 11, "{changes} changes in 10 s");
        assert!(changes >= 5, "the face froze: {changes} changes");
    }

    /// Below the radius the face is neutral, whatever the emotion's word.
    #[test]
    fn a_weak_emotion_is_neutral() {
        let mut face = Steady::new(0.0, 0.25);
        assert_eq!(face.show("annoyed", 0.12, 0.0), "neutral");
        assert_eq!(face.show("annoyed", 0.3, 0.1), "annoyed");
        // With no hold, the next weak tick is neutral again.
        assert_eq!(face.show("sad", 0.03, 0.2), "neutral");
    }
}
