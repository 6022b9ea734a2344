//! Lowering pest pairs into the plain syntax tree.
//!
//! The grammar guarantees the shape, so a pair that is not where it should be
//! is reported as an internal syntax error rather than unwrapped.

use pest::iterators::{Pair, Pairs};

use super::ast::*;
use super::grammar::Rule;
use crate::diag::{Code, Diagnostic};
use crate::source::{FileId, Span};

type Result<T> = std::result::Result<T, Diagnostic>;

struct Lower {
    file: FileId,
    /// Problems that do not stop lowering (a unit written wrongly): the
    /// tree is still built, and these are reported with it.
    problems: std::cell::RefCell<Vec<Diagnostic>>,
}

/// Lower the `file` pair; also returns the problems that did not stop it.
pub(super) fn file(file: FileId, root: Pair<'_, Rule>) -> Result<(MotiveFile, Vec<Diagnostic>)> {
    let cx = Lower {
        file,
        problems: std::cell::RefCell::new(Vec::new()),
    };
    let mut out = MotiveFile::default();
    for item in root.into_inner() {
        match item.as_rule() {
            Rule::motive => out.motives.push(cx.motive(item)?),
            Rule::hierarchy => {
                let block = cx.span(&item);
                // The keyword is silent in the grammar: it is the block's first word.
                let span = Span::new(cx.file, block.start as usize, block.start as usize + "hierarchy".len());
                let entries = cx.entries(item.into_inner())?;
                out.hierarchies.push(HierarchyDecl { entries, span });
            }
            _ => {}
        }
    }
    Ok((out, cx.problems.into_inner()))
}

impl Lower {
    fn span(&self, pair: &Pair<'_, Rule>) -> Span {
        let s = pair.as_span();
        Span::new(self.file, s.start(), s.end())
    }

    fn ident(&self, pair: &Pair<'_, Rule>) -> Ident {
        Ident {
            name: pair.as_str().to_string(),
            span: self.span(pair),
        }
    }

    fn bug(&self, span: Span, what: &str) -> Diagnostic {
        Diagnostic::new(Code::Syntax, format!("internal: unexpected {what} in the parse tree")).at(span)
    }

    fn next<'i>(&self, pairs: &mut Pairs<'i, Rule>, span: Span, what: &str) -> Result<Pair<'i, Rule>> {
        pairs.next().ok_or_else(|| self.bug(span, what))
    }

    fn number(&self, pair: &Pair<'_, Rule>) -> Result<f64> {
        let n: f64 = pair.as_str().parse().map_err(|_| self.bug(self.span(pair), "number"))?;
        if n.is_finite() {
            Ok(n)
        } else {
            Err(
                Diagnostic::new(Code::OutOfRange, format!("number `{}` is too large", pair.as_str()))
                    .at(self.span(pair))
                    .label("not a finite number"),
            )
        }
    }

    fn motive(&self, pair: Pair<'_, Rule>) -> Result<MotiveDecl> {
        let span = self.span(&pair);
        let mut inner = pair.into_inner();
        let name = self.ident(&self.next(&mut inner, span, "motive name")?);
        let properties = inner.map(|p| self.property(p)).collect::<Result<_>>()?;
        Ok(MotiveDecl { name, properties, span })
    }

    fn property(&self, pair: Pair<'_, Rule>) -> Result<Property> {
        let span = self.span(&pair);
        let kind = self.next(&mut pair.into_inner(), span, "property")?;
        let rule = kind.as_rule();
        let mut parts = kind.into_inner();
        let key = self.ident(&self.next(&mut parts, span, "property key")?);
        let value = match rule {
            Rule::cond_property => Value::Condition(self.condition(self.next(&mut parts, span, "condition")?)?),
            Rule::number_property => {
                let n = self.next(&mut parts, span, "number")?;
                Value::Number(self.number(&n)?, self.span(&n))
            }
            Rule::rate_property => {
                let rate = self.next(&mut parts, span, "rate")?;
                let rate_span = self.span(&rate);
                let mut inner = rate.into_inner();
                let n = self.next(&mut inner, rate_span, "number")?;
                let value = self.number(&n)?;
                let per = inner.next();
                if let Some(p) = per.as_ref().filter(|p| p.as_str() != "/s") {
                    self.problem(
                        Diagnostic::new(Code::UnitSyntax, format!("a rate is per second, not `{}`", p.as_str()))
                            .at(self.span(p))
                            .label("not `/s`")
                            .help(format!("write the change per second: `{} {}/s`", key.name, n.as_str())),
                    );
                }
                if per.is_none() {
                    self.problem(
                        Diagnostic::new(Code::UnitSyntax, format!("the rate `{}` has no `/s`", key.name))
                            .at(rate_span)
                            .label("per second?")
                            .help(format!(
                                "rates are per second: write `{} {}/s` (or use `{}` for a change per tick)",
                                key.name,
                                n.as_str(),
                                key.name.replace("rate", "step")
                            )),
                    );
                }
                Value::Rate(value, rate_span)
            }
            Rule::set_property => {
                let n = self.next(&mut parts, span, "number")?;
                Value::Set(self.number(&n)?, self.span(&n))
            }
            Rule::once_property => return Ok(self.keyword_property("once", span, key)),
            Rule::type_property => return Ok(self.keyword_property("type", span, key)),
            _ => Value::Unknown,
        };
        Ok(Property { key, value, span })
    }

    /// `once per X` and `type X` have a keyword but no key pair: the only
    /// ident is the value.
    fn keyword_property(&self, keyword: &str, span: Span, value: Ident) -> Property {
        let key = Ident {
            name: keyword.to_string(),
            span: Span {
                end: span.start + keyword.len() as u32,
                ..span
            },
        };
        let value = if keyword == "once" {
            Value::OncePer(value)
        } else {
            Value::Type(value)
        };
        Property { key, value, span }
    }

    fn entries(&self, pairs: Pairs<'_, Rule>) -> Result<Vec<Entry>> {
        let mut out = Vec::new();
        for pair in pairs {
            let span = self.span(&pair);
            match pair.as_rule() {
                Rule::motive_ref => out.push(Entry::Motive(self.ident(&pair))),
                Rule::group => {
                    let mut inner = pair.into_inner();
                    let name = self.ident(&self.next(&mut inner, span, "group name")?);
                    out.push(Entry::Group(name, self.entries(inner)?));
                }
                _ => return Err(self.bug(span, "hierarchy entry")),
            }
        }
        Ok(out)
    }

    fn condition(&self, pair: Pair<'_, Rule>) -> Result<Expr> {
        let span = self.span(&pair);
        self.expr(self.next(&mut pair.into_inner(), span, "condition")?)
    }

    fn expr(&self, pair: Pair<'_, Rule>) -> Result<Expr> {
        let span = self.span(&pair);
        match pair.as_rule() {
            Rule::or_expr => self.list(pair, ExprKind::Or),
            Rule::and_expr => self.list(pair, ExprKind::And),
            Rule::unary => {
                let mut inner: Vec<Pair<'_, Rule>> = pair.into_inner().collect();
                let held = inner.pop().ok_or_else(|| self.bug(span, "operand of `not`"))?;
                let e = self.expr(held)?;
                // `not not x` is `x`: keeping only the parity also keeps
                // the tree shallow whatever the input.
                if inner.len() % 2 == 0 {
                    Ok(e)
                } else {
                    Ok(Expr {
                        kind: ExprKind::Not(Box::new(e)),
                        span,
                    })
                }
            }
            Rule::held => {
                let mut inner = pair.into_inner();
                let e = self.expr(self.next(&mut inner, span, "held expression")?)?;
                match inner.next() {
                    Some(q) => Ok(Expr {
                        kind: ExprKind::Hold(Box::new(e), self.quantity(q)?),
                        span,
                    }),
                    None => Ok(e),
                }
            }
            Rule::comparison => {
                let mut inner = pair.into_inner();
                let lhs = self.ident(&self.next(&mut inner, span, "left side")?);
                let op = match self.next(&mut inner, span, "operator")?.as_str() {
                    "<" => CmpOp::Lt,
                    "<=" => CmpOp::Le,
                    ">" => CmpOp::Gt,
                    ">=" => CmpOp::Ge,
                    "==" => CmpOp::Eq,
                    _ => CmpOp::Ne,
                };
                let rhs = self.next(&mut inner, span, "right side")?;
                let rhs = match rhs.as_rule() {
                    Rule::quantity => Operand::Quantity(self.quantity(rhs)?),
                    _ => Operand::Symbol(self.ident(&rhs)),
                };
                Ok(Expr {
                    kind: ExprKind::Compare(lhs, op, rhs),
                    span,
                })
            }
            Rule::membership => {
                let mut inner = pair.into_inner();
                let lhs = self.ident(&self.next(&mut inner, span, "left side")?);
                let set = inner.map(|p| self.ident(&p)).collect();
                Ok(Expr {
                    kind: ExprKind::In(lhs, set),
                    span,
                })
            }
            Rule::name => Ok(Expr {
                kind: ExprKind::Name(self.ident(&pair)),
                span,
            }),
            _ => Err(self.bug(span, "expression")),
        }
    }

    /// `and`/`or` lists; a list of one is just its element.
    fn list(&self, pair: Pair<'_, Rule>, make: fn(Vec<Expr>) -> ExprKind) -> Result<Expr> {
        let span = self.span(&pair);
        let mut items = pair.into_inner().map(|p| self.expr(p)).collect::<Result<Vec<_>>>()?;
        if items.len() == 1 {
            items.pop().ok_or_else(|| self.bug(span, "empty list"))
        } else {
            Ok(Expr {
                kind: make(items),
                span,
            })
        }
    }

    fn problem(&self, d: Diagnostic) {
        self.problems.borrow_mut().push(d);
    }

    fn quantity(&self, pair: Pair<'_, Rule>) -> Result<Quantity> {
        let span = self.span(&pair);
        let mut inner = pair.into_inner();
        let number = self.next(&mut inner, span, "number")?;
        let value = self.number(&number)?;
        let unit_of = |s: &str| match s {
            "m" => Unit::Metre,
            "ms" => Unit::Millisecond,
            _ => Unit::Second,
        };
        let (unit, bad_unit) = match inner.next() {
            None => (None, false),
            Some(u) if u.as_rule() == Rule::unit => (Some(unit_of(u.as_str())), false),
            Some(u) if u.as_rule() == Rule::spaced_unit => {
                let written = u.as_str().trim_start();
                self.problem(
                    Diagnostic::new(Code::UnitSyntax, "no space between a number and its unit")
                        .at(self.span(&u))
                        .label("unit written apart")
                        .help(format!("write `{}{written}`", number.as_str())),
                );
                (Some(unit_of(written)), true)
            }
            Some(u) => {
                self.problem(
                    Diagnostic::new(Code::UnitSyntax, format!("unknown unit `{}`", u.as_str()))
                        .at(self.span(&u))
                        .label("not a unit")
                        .help(
                            "the units are `m` (metres), `s` (seconds) and `ms` (milliseconds): `0.45m`, `2s`, `500ms`",
                        ),
                );
                (None, true)
            }
        };
        Ok(Quantity {
            value,
            unit,
            bad_unit,
            span,
        })
    }
}
