//! A pure ARFF parser (dense format, numeric and nominal attributes, `?` for missing values,
//! optional `{weight}` after a row) over `&str`; errors name the line and what was expected.

use crate::dataset::{Attribute, AttributeKind, Dataset, DatasetError};

/// What went wrong on a line of an ARFF text.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("arff line {line}: {kind}")]
pub struct ArffError {
    /// 1-based line number.
    pub line: usize,
    /// What was expected there.
    pub kind: ArffErrorKind,
}

/// The kinds of ARFF errors.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ArffErrorKind {
    /// A header line that is none of `@relation`, `@attribute`, `@data`.
    #[error("expected `@relation`, `@attribute NAME TYPE` or `@data`, got `{0}`")]
    UnexpectedHeader(String),
    /// `@attribute` without a usable name or type.
    #[error("expected `@attribute NAME TYPE`, got `{0}`")]
    BadAttribute(String),
    /// A type this learner does not handle.
    #[error("attribute `{name}` has type `{ty}`; expected `numeric`, `real`, `integer` or `{{v1,v2,...}}`")]
    UnsupportedType {
        /// Attribute name.
        name: String,
        /// Type as written.
        ty: String,
    },
    /// A quote that never closes.
    #[error("unterminated quote in `{0}`")]
    UnterminatedQuote(String),
    /// A data row with the wrong number of values.
    #[error("expected {expected} comma-separated values, got {got}")]
    RowLength {
        /// Values found.
        got: usize,
        /// Attributes declared.
        expected: usize,
    },
    /// A numeric attribute with a non-number.
    #[error("attribute `{attr}` expects a number, got `{got}`")]
    NotANumber {
        /// Attribute name.
        attr: String,
        /// The offending token.
        got: String,
    },
    /// A nominal attribute with an undeclared label.
    #[error("attribute `{attr}` expects one of {{{expected}}}, got `{got}`")]
    UnknownLabel {
        /// Attribute name.
        attr: String,
        /// The declared labels.
        expected: String,
        /// The offending token.
        got: String,
    },
    /// A bad `{weight}` suffix.
    #[error("expected an instance weight `{{w}}` (a finite number, 0 or more), got `{0}`")]
    BadWeight(String),
    /// Sparse rows are not supported.
    #[error("sparse rows `{{i v, ...}}` are not supported, expected dense comma-separated values")]
    Sparse,
    /// The class (last) attribute is numeric, or there is none.
    #[error("{0}")]
    Header(DatasetError),
    /// End of text before `@data`.
    #[error("expected `@data` before the end of the file")]
    NoData,
}

fn err(line: usize, kind: ArffErrorKind) -> ArffError {
    ArffError { line, kind }
}

/// Splits on commas outside quotes, unquoting each token; tokens are trimmed.
fn split_tokens(text: &str, line: usize) -> Result<Vec<String>, ArffError> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut chars = text.chars().peekable();
    let mut quoted_token = false;
    loop {
        match chars.next() {
            None => break,
            Some(',') => {
                out.push(finish(&cur, quoted_token));
                cur.clear();
                quoted_token = false;
            }
            Some(q @ ('\'' | '"')) if cur.trim().is_empty() => {
                cur.clear();
                quoted_token = true;
                let mut closed = false;
                while let Some(c) = chars.next() {
                    if c == '\\' {
                        if let Some(n) = chars.next() {
                            cur.push(unescape(n));
                        }
                    } else if c == q {
                        closed = true;
                        break;
                    } else {
                        cur.push(c);
                    }
                }
                if !closed {
                    return Err(err(
                        line,
                        ArffErrorKind::UnterminatedQuote(text.to_string()),
                    ));
                }
            }
            Some(c) => {
                if !quoted_token {
                    cur.push(c);
                }
            }
        }
    }
    out.push(finish(&cur, quoted_token));
    Ok(out)
}

fn finish(cur: &str, quoted: bool) -> String {
    if quoted {
        cur.to_string()
    } else {
        cur.trim().to_string()
    }
}

fn unescape(c: char) -> char {
    match c {
        'n' => '\n',
        't' => '\t',
        'r' => '\r',
        other => other,
    }
}

/// Reads one possibly quoted word from the start of `s`; returns it and the rest.
fn take_word(s: &str, line: usize) -> Result<(String, &str), ArffError> {
    let s = s.trim_start();
    let mut chars = s.char_indices();
    match chars.next() {
        Some((_, q @ ('\'' | '"'))) => {
            let mut word = String::new();
            let mut escaped = false;
            for (i, c) in chars {
                if escaped {
                    word.push(unescape(c));
                    escaped = false;
                } else if c == '\\' {
                    escaped = true;
                } else if c == q {
                    return Ok((word, &s[i + 1..]));
                } else {
                    word.push(c);
                }
            }
            Err(err(line, ArffErrorKind::UnterminatedQuote(s.to_string())))
        }
        Some(_) => {
            let end = s
                .find(|c: char| c.is_whitespace() || c == '{')
                .unwrap_or(s.len());
            Ok((s[..end].to_string(), &s[end..]))
        }
        None => Ok((String::new(), s)),
    }
}

/// Parses an ARFF text. The last attribute is the class and must be nominal.
pub fn parse_arff(text: &str) -> Result<Dataset, ArffError> {
    let mut relation = String::new();
    let mut attributes: Vec<Attribute> = Vec::new();
    let mut lines = text.lines().enumerate();
    let mut data_line = None;
    for (i, raw) in lines.by_ref() {
        let line_no = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('%') {
            continue;
        }
        let lower = line.to_ascii_lowercase();
        if lower.starts_with("@relation") {
            let (name, _) = take_word(&line["@relation".len()..], line_no)?;
            relation = name;
        } else if lower.starts_with("@attribute") {
            let (name, rest) = take_word(&line["@attribute".len()..], line_no)?;
            let ty = rest.trim();
            if name.is_empty() || ty.is_empty() {
                return Err(err(line_no, ArffErrorKind::BadAttribute(line.to_string())));
            }
            let kind = if let Some(inner) = ty.strip_prefix('{') {
                let inner = inner
                    .strip_suffix('}')
                    .ok_or_else(|| err(line_no, ArffErrorKind::BadAttribute(line.to_string())))?;
                AttributeKind::Nominal {
                    values: split_tokens(inner, line_no)?,
                }
            } else {
                match ty.to_ascii_lowercase().as_str() {
                    "numeric" | "real" | "integer" => AttributeKind::Numeric,
                    _ => {
                        return Err(err(
                            line_no,
                            ArffErrorKind::UnsupportedType {
                                name,
                                ty: ty.to_string(),
                            },
                        ))
                    }
                }
            };
            attributes.push(Attribute { name, kind });
        } else if lower.starts_with("@data") {
            data_line = Some(line_no);
            break;
        } else {
            return Err(err(
                line_no,
                ArffErrorKind::UnexpectedHeader(line.to_string()),
            ));
        }
    }
    let header_end = data_line.ok_or_else(|| err(text.lines().count(), ArffErrorKind::NoData))?;
    let mut data = Dataset::new(relation, attributes.clone())
        .map_err(|e| err(header_end, ArffErrorKind::Header(e)))?;
    let mut row = vec![0.0; attributes.len()];
    for (i, raw) in lines {
        let line_no = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('%') {
            continue;
        }
        if line.starts_with('{') {
            return Err(err(line_no, ArffErrorKind::Sparse));
        }
        let (body, weight) = split_weight(line, line_no)?;
        let tokens = split_tokens(body, line_no)?;
        if tokens.len() != attributes.len() {
            return Err(err(
                line_no,
                ArffErrorKind::RowLength {
                    got: tokens.len(),
                    expected: attributes.len(),
                },
            ));
        }
        for ((slot, tok), attr) in row.iter_mut().zip(&tokens).zip(&attributes) {
            *slot = parse_value(tok, attr, line_no)?;
        }
        data.push(&row, weight)
            .map_err(|e| err(line_no, ArffErrorKind::Header(e)))?;
    }
    Ok(data)
}

/// Splits a trailing `{w}` instance weight off a dense row.
fn split_weight(line: &str, line_no: usize) -> Result<(&str, f64), ArffError> {
    if let Some(stripped) = line.strip_suffix('}') {
        if let Some(open) = stripped.rfind('{') {
            let body = stripped[..open].trim_end();
            if let Some(body) = body.strip_suffix(',') {
                let w_text = stripped[open + 1..].trim();
                let w: f64 = w_text
                    .parse()
                    .map_err(|_| err(line_no, ArffErrorKind::BadWeight(w_text.to_string())))?;
                // A NaN or negative weight would poison every count PART makes (a rule
                // `: p (NaN)`); Weka's own reader takes such values, Touchline does not.
                if !w.is_finite() || w < 0.0 {
                    return Err(err(line_no, ArffErrorKind::BadWeight(w_text.to_string())));
                }
                return Ok((body, w));
            }
        }
    }
    Ok((line, 1.0))
}

fn parse_value(tok: &str, attr: &Attribute, line: usize) -> Result<f64, ArffError> {
    if tok == "?" {
        return Ok(f64::NAN);
    }
    match &attr.kind {
        AttributeKind::Numeric => tok.parse::<f64>().map_err(|_| {
            err(
                line,
                ArffErrorKind::NotANumber {
                    attr: attr.name.clone(),
                    got: tok.to_string(),
                },
            )
        }),
        AttributeKind::Nominal { values } => values
            .iter()
            .position(|v| v == tok)
            .map(|i| i as f64)
            .ok_or_else(|| {
                err(
                    line,
                    ArffErrorKind::UnknownLabel {
                        attr: attr.name.clone(),
                        expected: values.join(","),
                        got: tok.to_string(),
                    },
                )
            }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = "% comment\n@relation 'tiny set'\n@attribute 'a b' numeric\n\
        @ATTRIBUTE c {'x y', z}\n@attribute class {yes,no}\n\n@data\n1.5,'x y',yes\n?, z ,no,{2}\n";

    #[test]
    fn check_parse_small() {
        let d = parse_arff(SMALL).unwrap();
        assert_eq!(d.relation, "tiny set");
        assert_eq!(d.attributes()[0].name, "a b");
        assert_eq!(
            d.attributes()[1].values(),
            &["x y".to_string(), "z".to_string()]
        );
        assert_eq!(d.len(), 2);
        assert_eq!(d.value(0, 0), 1.5);
        assert!(d.value(1, 0).is_nan());
        assert_eq!(d.value(1, 1), 1.0);
        assert_eq!(d.class_of(1), Some(1));
        assert_eq!(d.weight(1), 2.0);
    }

    fn check_error(text: &str, expected: &str) {
        assert_eq!(parse_arff(text).unwrap_err().to_string(), expected);
    }

    #[test]
    fn check_errors_name_line_and_expectation() {
        check_error(
            "@relation r\n@attribute a numeric\n@attribute c {p,q}\n@data\n1,p\nabc,q\n",
            "arff line 6: attribute `a` expects a number, got `abc`",
        );
        check_error(
            "@relation r\n@attribute a numeric\n@attribute c {p,q}\n@data\n1,r\n",
            "arff line 5: attribute `c` expects one of {p,q}, got `r`",
        );
        check_error(
            "@relation r\n@attribute a numeric\n@attribute c {p,q}\n@data\n1\n",
            "arff line 5: expected 2 comma-separated values, got 1",
        );
        check_error(
            "@relation r\n@attribute a string\n",
            "arff line 2: attribute `a` has type `string`; expected `numeric`, `real`, `integer` or `{v1,v2,...}`",
        );
        check_error(
            "@relation r\nhello\n",
            "arff line 2: expected `@relation`, `@attribute NAME TYPE` or `@data`, got `hello`",
        );
        check_error(
            "@relation r\n@attribute a numeric\n@attribute c numeric\n@data\n",
            "arff line 4: class attribute `c` must be nominal",
        );
        check_error(
            "@relation r\n@attribute c {p}\n",
            "arff line 2: expected `@data` before the end of the file",
        );
        for w in ["NaN", "-1", "inf"] {
            check_error(
                &format!("@relation r\n@attribute a numeric\n@attribute c {{p,q}}\n@data\n1,p,{{{w}}}\n"),
                &format!("arff line 5: expected an instance weight `{{w}}` (a finite number, 0 or more), got `{w}`"),
            );
        }
    }
}
