//! Resolving a scenario's `[[expect]]` tables: motives, emotions and
//! gestures by name; every field of an expectation is checked.

use super::expect::{ActionCheck, Check, Expect};
use super::resolve::Cx;
use super::table::{ActionTable, ExpectTable, OneOrMany};
use crate::diag::{Code, Diagnostic};
use crate::model::{EmotionId, MotiveId};
use crate::source::Span;
use crate::tables::Spanned;

impl Cx<'_> {
    /// A motive name, or `"none"`.
    fn motive(&mut self, name: &Spanned<String>) -> Option<Option<MotiveId>> {
        if name.get_ref() == "none" {
            return Some(None);
        }
        let found = self.model.motive_by_name(name.get_ref());
        if found.is_none() {
            let span = self.span(name);
            self.diags.push(
                Diagnostic::new(Code::UnknownName, format!("unknown motive `{}`", name.get_ref()))
                    .at(span)
                    .did_you_mean(
                        span,
                        name.get_ref(),
                        self.model.motives().iter().map(|m| m.name.as_str()),
                    ),
            );
            return None;
        }
        Some(found)
    }

    /// An emotion name.
    fn emotion(&mut self, name: &str, span: Span) -> Option<EmotionId> {
        let found = self.model.space().id(name);
        if found.is_none() {
            self.diags.push(
                Diagnostic::new(Code::UnknownName, format!("unknown emotion `{name}`"))
                    .at(span)
                    .did_you_mean(span, name, self.model.space().names()),
            );
        }
        found
    }

    pub(super) fn expect(&mut self, e: &Spanned<ExpectTable>) -> Option<Expect> {
        let span = self.span(e);
        let t = e.get_ref();
        // Every field is checked, whatever the others hold, so that one
        // look shows every problem of the expectation.
        let mut ok = true;
        let window = match (&t.at, &t.from, &t.to) {
            (Some(at), None, None) => Some((*at.get_ref(), None)),
            (None, Some(a), Some(b)) if a.get_ref() <= b.get_ref() => Some((*a.get_ref(), Some(*b.get_ref()))),
            _ => {
                self.diags.push(
                    Diagnostic::new(
                        Code::Scenario,
                        "an expectation needs `at`, or `from` and `to` with from <= to",
                    )
                    .at(span)
                    .help("e.g. `at = 3.0` or `from = 2.0` and `to = 5.0` (seconds)"),
                );
                None
            }
        };
        let share = self.share(t, window.is_some_and(|(_, to)| to.is_some()), &mut ok);
        let mut checks = Vec::new();
        if let Some(w) = &t.winner {
            match self.motive(w) {
                Some(m) => checks.push(Check::Winner(m)),
                None => ok = false,
            }
        }
        if let Some(em) = &t.emotion {
            let s = self.span(em);
            let names: Vec<&str> = match em.get_ref() {
                OneOrMany::One(n) => vec![n.as_str()],
                OneOrMany::Many(ns) => ns.iter().map(String::as_str).collect(),
            };
            let ids: Vec<Option<EmotionId>> = names.iter().map(|n| self.emotion(n, s)).collect();
            match ids.into_iter().collect::<Option<Vec<_>>>() {
                Some(ids) => checks.push(Check::Emotion(ids)),
                None => ok = false,
            }
        }
        let engaged = match t
            .state
            .as_ref()
            .map(|s| (crate::engine::Engagement::from_name(s.get_ref()), s))
        {
            None => None,
            Some((Some(e), _)) => Some(e == crate::engine::Engagement::Engaged),
            Some((None, s)) => {
                self.diags
                    .push(Diagnostic::new(Code::Scenario, "`state` is `idle` or `engaged`").at(self.span(s)));
                ok = false;
                None
            }
        };
        let satisfaction = match &t.satisfaction {
            Some(r) => match r.get_ref().as_slice() {
                [lo, hi] if lo <= hi => Some((*lo, *hi)),
                _ => {
                    self.diags
                        .push(Diagnostic::new(Code::Scenario, "`satisfaction` is a range `[lo, hi]`").at(self.span(r)));
                    ok = false;
                    None
                }
            },
            None => None,
        };
        if let Some(m) = &t.motive {
            match self.motive(m) {
                Some(Some(id)) => checks.push(Check::Motive {
                    id,
                    engaged,
                    active: t.active,
                    satisfaction,
                }),
                Some(None) => {
                    self.diags
                        .push(Diagnostic::new(Code::Scenario, "`motive` needs a motive name").at(self.span(m)));
                    ok = false;
                }
                None => ok = false,
            }
        } else if t.state.is_some() || t.active.is_some() || t.satisfaction.is_some() {
            self.diags
                .push(Diagnostic::new(Code::Scenario, "`state`, `active` and `satisfaction` need a `motive`").at(span));
            ok = false;
        }
        if let Some(a) = &t.action {
            match self.action(a.get_ref()) {
                Some(c) => checks.push(Check::Action(c)),
                None => ok = false,
            }
        }
        if checks.is_empty() && ok {
            self.diags.push(
                Diagnostic::new(Code::Scenario, "an expectation that checks nothing")
                    .at(span)
                    .help("give `winner`, `emotion`, `motive` (with `state`, `active` or `satisfaction`) or `action`"),
            );
            return None;
        }
        let (from, to) = window?;
        ok.then_some(Expect {
            span,
            from,
            to,
            share,
            checks,
        })
    }

    /// `share`: in (0, 1], and only over a range (`at` is one tick).
    fn share(&mut self, t: &ExpectTable, range: bool, ok: &mut bool) -> f64 {
        let Some(share) = &t.share else {
            return 1.0;
        };
        let value = *share.get_ref();
        let problem = if !(value > 0.0 && value <= 1.0) {
            Some(format!(
                "`share` is a part of the range's ticks, in (0, 1], not {value}"
            ))
        } else if !range {
            Some("`share` needs a range: `from` and `to` (`at` checks one tick)".to_string())
        } else {
            None
        };
        match problem {
            Some(message) => {
                self.diags.push(
                    Diagnostic::new(Code::Scenario, message)
                        .at(self.span(share))
                        .help("e.g. `share = 0.75`: each check holds at three ticks in four of the range"),
                );
                *ok = false;
                1.0
            }
            None => value,
        }
    }

    fn action(&mut self, a: &ActionTable) -> Option<ActionCheck> {
        let emotion = a.emotion.as_ref().map(|e| self.emotion(e.get_ref(), self.span(e)));
        let motive = a.motive.as_ref().map(|m| self.motive(m));
        let gesture = a.gesture.as_ref().map(|g| {
            let names = &self.model.behaviours().gestures;
            let found = names.iter().position(|x| x.name == *g.get_ref());
            if found.is_none() {
                let span = self.span(g);
                self.diags.push(
                    Diagnostic::new(Code::UnknownName, format!("unknown gesture `{}`", g.get_ref()))
                        .at(span)
                        .did_you_mean(span, g.get_ref(), names.iter().map(|x| x.name.as_str())),
                );
            }
            found
        });
        Some(ActionCheck {
            emotion: emotion.map_or(Some(None), |e| e.map(Some))?,
            motive: motive.map_or(Some(None), |m| m.map(Some))?,
            speech: a.speech.clone(),
            gesture: gesture.map_or(Some(None), |g| g.map(Some))?,
        })
    }
}
