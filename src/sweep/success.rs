//! `--success EXPR`: when a run counts as a success, for the summary's success rate.
//!
//! ```text
//! expr  := and ( ("||" | "or") and )*
//! and   := atom ( ("&&" | "and") atom )*
//! atom  := "(" expr ")" | "!" atom | "not" atom | COLUMN OP NUMBER | COLUMN
//! OP    := "<" | "<=" | ">" | ">=" | "==" | "!="
//! ```
//!
//! `COLUMN` is a row column (`settling_time_2pct`, `cost.J`, `tracking.final_position_error`);
//! a bare column must be boolean (`inputs_within_bounds`). A failed run, or an empty cell, is
//! never a success.

use super::row::{Cell, ColumnType, Schema};
use super::SweepError;

/// A parsed `--success` expression over a schema's columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Success {
    /// The expression as given.
    pub text: String,
    expr: Expr,
    error_column: usize,
}

#[derive(Debug, Clone, PartialEq)]
enum Expr {
    Or(Box<Expr>, Box<Expr>),
    And(Box<Expr>, Box<Expr>),
    Not(Box<Expr>),
    Compare(usize, Op, f64),
    IsTrue(usize),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Name(String),
    Number(f64),
    Op(Op),
    And,
    Or,
    Not,
    Open,
    Close,
}

fn tokens(text: &str) -> Result<Vec<Token>, String> {
    let mut out = Vec::new();
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let two: String = chars[i..chars.len().min(i + 2)].iter().collect();
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let (token, width) = match two.as_str() {
            "<=" => (Token::Op(Op::Le), 2),
            ">=" => (Token::Op(Op::Ge), 2),
            "==" => (Token::Op(Op::Eq), 2),
            "!=" => (Token::Op(Op::Ne), 2),
            "&&" => (Token::And, 2),
            "||" => (Token::Or, 2),
            _ => match c {
                '<' => (Token::Op(Op::Lt), 1),
                '>' => (Token::Op(Op::Gt), 1),
                '!' => (Token::Not, 1),
                '(' => (Token::Open, 1),
                ')' => (Token::Close, 1),
                _ => {
                    let start = i;
                    let numeric = c.is_ascii_digit() || c == '-' || c == '+' || c == '.';
                    let mut j = i + 1;
                    while j < chars.len() {
                        let d = chars[j];
                        let more = if numeric {
                            d.is_ascii_alphanumeric()
                                || d == '.'
                                || ((d == '-' || d == '+') && matches!(chars[j - 1], 'e' | 'E'))
                        } else {
                            d.is_alphanumeric() || d == '_' || d == '.'
                        };
                        if !more {
                            break;
                        }
                        j += 1;
                    }
                    let word: String = chars[start..j].iter().collect();
                    let token = if numeric {
                        match word.parse::<f64>() {
                            Ok(x) if x.is_finite() => Token::Number(x),
                            _ => return Err(format!("`{word}` is not a number")),
                        }
                    } else if c.is_alphabetic() || c == '_' {
                        match word.as_str() {
                            "and" => Token::And,
                            "or" => Token::Or,
                            "not" => Token::Not,
                            _ => Token::Name(word),
                        }
                    } else {
                        return Err(format!("unexpected `{c}`"));
                    };
                    (token, j - start)
                }
            },
        };
        out.push(token);
        i += width;
    }
    Ok(out)
}

struct Parser<'a> {
    tokens: Vec<Token>,
    at: usize,
    schema: &'a Schema,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.at)
    }

    fn next(&mut self) -> Option<Token> {
        let t = self.tokens.get(self.at).cloned();
        self.at += 1;
        t
    }

    fn or(&mut self) -> Result<Expr, String> {
        let mut e = self.and()?;
        while self.peek() == Some(&Token::Or) {
            self.at += 1;
            e = Expr::Or(Box::new(e), Box::new(self.and()?));
        }
        Ok(e)
    }

    fn and(&mut self) -> Result<Expr, String> {
        let mut e = self.atom()?;
        while self.peek() == Some(&Token::And) {
            self.at += 1;
            e = Expr::And(Box::new(e), Box::new(self.atom()?));
        }
        Ok(e)
    }

    fn column(&self, name: &str) -> Result<usize, String> {
        self.schema.index_of(name).ok_or_else(|| {
            let names: Vec<&str> =
                self.schema.columns.iter().filter(|c| c.ty != ColumnType::Text).map(|c| c.name.as_str()).collect();
            format!("no column `{name}` (the rows have: {})", names.join(", "))
        })
    }

    fn atom(&mut self) -> Result<Expr, String> {
        match self.next() {
            Some(Token::Open) => {
                let e = self.or()?;
                match self.next() {
                    Some(Token::Close) => Ok(e),
                    _ => Err("a `(` is not closed".into()),
                }
            }
            Some(Token::Not) => Ok(Expr::Not(Box::new(self.atom()?))),
            Some(Token::Name(name)) => {
                let col = self.column(&name)?;
                if let Some(Token::Op(op)) = self.peek().cloned() {
                    self.at += 1;
                    let Some(Token::Number(x)) = self.next() else {
                        return Err(format!("`{name}` is compared with something that is not a number"));
                    };
                    if !matches!(self.schema.columns[col].ty, ColumnType::Number | ColumnType::Index) {
                        return Err(format!("`{name}` is not a numeric column"));
                    }
                    Ok(Expr::Compare(col, op, x))
                } else if self.schema.columns[col].ty == ColumnType::Bool {
                    Ok(Expr::IsTrue(col))
                } else {
                    Err(format!("`{name}` is not boolean: compare it, e.g. `{name} < 15`"))
                }
            }
            Some(t) => Err(format!("expected a column, `(` or `!`, got {t:?}")),
            None => Err("the expression ends too early".into()),
        }
    }
}

impl Success {
    /// Parses `text` against `schema`'s columns.
    pub fn parse(text: &str, schema: &Schema) -> Result<Success, SweepError> {
        let err = |m: String| SweepError::arg("--success", text, m);
        let tokens = tokens(text).map_err(err)?;
        let mut p = Parser { tokens, at: 0, schema };
        let expr = p.or().map_err(err)?;
        if let Some(t) = p.peek() {
            return Err(err(format!("unexpected {t:?} after the expression")));
        }
        let error_column = schema.index_of(super::row::ERROR_COLUMN).unwrap_or(0);
        Ok(Success { text: text.to_string(), expr, error_column })
    }

    /// True when the row is a success.
    pub fn holds(&self, row: &[Cell]) -> bool {
        fn eval(e: &Expr, row: &[Cell]) -> bool {
            match e {
                Expr::Or(a, b) => eval(a, row) || eval(b, row),
                Expr::And(a, b) => eval(a, row) && eval(b, row),
                Expr::Not(a) => !eval(a, row),
                Expr::IsTrue(c) => matches!(row.get(*c), Some(Cell::Bool(true))),
                Expr::Compare(c, op, x) => match row.get(*c).and_then(Cell::number) {
                    None => false,
                    Some(v) => match op {
                        Op::Lt => v < *x,
                        Op::Le => v <= *x,
                        Op::Gt => v > *x,
                        Op::Ge => v >= *x,
                        Op::Eq => v == *x,
                        Op::Ne => v != *x,
                    },
                },
            }
        }
        let failed = !matches!(row.get(self.error_column), Some(Cell::Empty) | None);
        !failed && eval(&self.expr, row)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn schema() -> Schema {
        let reference = serde_json::json!({"settling_time_2pct": 10.0, "ok": true, "cost": {"J": 2.0}, "u2": "dre"});
        Schema::new(&[("controller.alpha".into(), ColumnType::Number)], &reference)
    }

    fn row(t: &str, ok: bool, j: &str, error: &str) -> Vec<Cell> {
        let num = |s: &str| if s.is_empty() { Cell::Empty } else { Cell::Number(s.into()) };
        // run, controller.alpha, error, cost.J, ok, settling_time_2pct, u2
        vec![num("0"), num("1.0"), Cell::text(error.into()), num(j), Cell::Bool(ok), num(t), Cell::Text("dre".into())]
    }

    #[test]
    fn expressions_evaluate_on_rows() {
        let s = schema();
        let e = Success::parse("settling_time_2pct < 15", &s).unwrap();
        assert!(e.holds(&row("10.7", true, "2", "")));
        assert!(!e.holds(&row("15", true, "2", "")));
        assert!(!e.holds(&row("", true, "2", "")), "an empty cell is no success");
        assert!(!e.holds(&row("1", true, "2", "--set x: bad")), "a failed run is no success");
        let e = Success::parse("settling_time_2pct<=15 && (ok or cost.J > 3) and not cost.J == 9", &s).unwrap();
        assert!(e.holds(&row("15", true, "2", "")));
        assert!(!e.holds(&row("15", false, "2", "")));
        assert!(e.holds(&row("15", false, "4", "")));
        assert!(!e.holds(&row("15", true, "9", "")));
        assert!(Success::parse("!ok || controller.alpha >= 1e-3", &s).unwrap().holds(&row("1", true, "1", "")));
    }

    #[test]
    fn bad_expressions_name_the_argument() {
        let s = schema();
        for (text, says) in [
            ("settling < 15", "no column `settling`"),
            ("settling_time_2pct", "not boolean"),
            ("u2 < 3", "not a numeric column"),
            ("ok &&", "ends too early"),
            ("(ok", "not closed"),
            ("ok ok", "after the expression"),
            ("cost.J < x", "not a number"),
            ("cost.J < 1x", "`1x` is not a number"),
        ] {
            let e = Success::parse(text, &s).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--success {text}: ")) && e.contains(says), "{e}");
        }
    }
}
