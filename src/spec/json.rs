//! fmrbenchmark version-0 JSON problem instances, read and written.

use serde_json::Value;

use super::{Problem, Region};
use crate::geometry::{Polytope, Shape};
use crate::ltl;
use crate::syntax::{is_reserved, Span, SpecError, SpecErrorKind, SpecErrors};

/// Reads a version-0 problem instance; its formula is the benchmark's
/// `G !(obstacles) & G F goal_0 & ... & G F goal_k`.
///
/// Regions whose H rows are `±e_j` become boxes (read exactly); others stay
/// polytopes. The output dimension is the column count of `Y`'s H; `Xinit`
/// must hold a multiple of it, which gives the order.
pub fn from_json(name: &str, src: &str) -> Result<Problem, SpecErrors> {
    let fail = |errors: Vec<SpecError>| SpecErrors::new(name, src, errors);
    let value: Value = serde_json::from_str(src).map_err(|e| {
        let offset = offset_of(src, e.line(), e.column());
        fail(vec![SpecError::new(
            SpecErrorKind::Json,
            offset..(offset + 1).min(src.len()).max(offset),
            format!("invalid JSON: {e}"),
        )])
    })?;
    let reader = Reader { src };
    reader.problem(&value).map_err(|e| fail(vec![e]))
}

/// Byte offset of a 1-based line and column as serde_json reports them.
fn offset_of(src: &str, line: usize, column: usize) -> usize {
    let line_start: usize = src
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    (line_start + column.saturating_sub(1)).min(src.len())
}

struct Reader<'a> {
    src: &'a str,
}

impl Reader<'_> {
    /// The span of the first occurrence of `"key"` in the source, for diagnostics.
    fn span_of(&self, key: &str) -> Span {
        let quoted = format!("\"{key}\"");
        match self.src.find(&quoted) {
            Some(i) => i..i + quoted.len(),
            None => 0..self.src.len().min(1),
        }
    }

    /// The span of the label's string in the source: the first `"label"`
    /// key whose value decodes to `label` (escapes such as `\u0000` and
    /// `\u00e9` included).
    fn span_of_label(&self, label: &str) -> Span {
        let key = "\"label\"";
        let mut from = 0;
        while let Some(found) = self.src[from..].find(key) {
            let after = from + found + key.len();
            let rest = &self.src[after..];
            let colon = rest.find(':').map_or(0, |c| c + 1);
            let value_start =
                after + colon + (rest[colon..].len() - rest[colon..].trim_start().len());
            let mut stream =
                serde_json::Deserializer::from_str(&self.src[value_start..]).into_iter::<String>();
            if let Some(Ok(text)) = stream.next() {
                if text == label {
                    return value_start..value_start + stream.byte_offset();
                }
            }
            from = after;
        }
        0..self.src.len().min(1)
    }

    fn error(&self, key: &str, message: impl Into<String>) -> SpecError {
        SpecError::new(SpecErrorKind::Json, self.span_of(key), message)
    }

    fn field<'v>(
        &self,
        object: &'v Value,
        key: &str,
        context: &str,
    ) -> Result<&'v Value, SpecError> {
        object.get(key).ok_or_else(|| {
            SpecError::new(
                SpecErrorKind::Json,
                0..self.src.len().min(1),
                format!("{context} lacks the field \"{key}\""),
            )
        })
    }

    fn numbers(&self, value: &Value, key: &str) -> Result<Vec<f64>, SpecError> {
        let items = value
            .as_array()
            .ok_or_else(|| self.error(key, format!("\"{key}\" must be an array of numbers")))?;
        items
            .iter()
            .map(|v| {
                v.as_f64().ok_or_else(|| {
                    self.error(key, format!("\"{key}\" must hold only numbers, found {v}"))
                })
            })
            .collect()
    }

    fn polytope(
        &self,
        value: &Value,
        key: &str,
        dims: Option<usize>,
    ) -> Result<Polytope, SpecError> {
        if !value.is_object() {
            return Err(self.error(
                key,
                format!("\"{key}\" must be an object with \"H\" and \"K\""),
            ));
        }
        let h_value = self.field(value, "H", &format!("\"{key}\""))?;
        let rows = h_value.as_array().ok_or_else(|| {
            self.error(key, format!("\"H\" of \"{key}\" must be an array of rows"))
        })?;
        let h = rows
            .iter()
            .map(|r| self.numbers(r, key))
            .collect::<Result<Vec<_>, _>>()?;
        let k = self.numbers(self.field(value, "K", &format!("\"{key}\""))?, key)?;
        if h.is_empty() {
            return Err(self.error(key, format!("\"{key}\" has no rows")));
        }
        if h.len() != k.len() {
            return Err(self.error(
                key,
                format!(
                    "\"{key}\" has {} rows in H but {} entries in K",
                    h.len(),
                    k.len()
                ),
            ));
        }
        let width = dims.unwrap_or(h[0].len());
        if width == 0 || h.iter().any(|r| r.len() != width) {
            return Err(self.error(
                key,
                format!(
                    "every row of H in \"{key}\" must have {width} entries (the output dimension)"
                ),
            ));
        }
        let p = Polytope { h, k };
        match p.as_box() {
            Some(b) if b.is_empty() => Err(SpecError::new(
                SpecErrorKind::EmptyOrUnbounded,
                self.span_of(key),
                format!("\"{key}\" is empty: some axis has its lower bound above its upper bound"),
            )),
            None if p.h.len() <= width => Err(SpecError::new(
                SpecErrorKind::EmptyOrUnbounded,
                self.span_of(key),
                format!(
                    "\"{key}\" is unbounded: {width} dimensions need at least {} rows",
                    width + 1
                ),
            )),
            _ => Ok(p),
        }
    }

    fn regions(&self, value: &Value, key: &str, dims: usize) -> Result<Vec<Region>, SpecError> {
        let items = value
            .as_array()
            .ok_or_else(|| self.error(key, format!("\"{key}\" must be an array of regions")))?;
        items
            .iter()
            .map(|item| {
                let label = self
                    .field(item, "label", &format!("a region in \"{key}\""))?
                    .as_str()
                    .ok_or_else(|| self.error(key, "a region's \"label\" must be a string"))?;
                let valid = label.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
                    && label.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                    && !is_reserved(label);
                if !valid {
                    return Err(SpecError::new(
                        SpecErrorKind::Json,
                        self.span_of_label(label),
                        format!("label {} is not a usable proposition name (ASCII letters, digits and _, not a keyword or an operator such as GF)", serde_json::Value::from(label)),
                    ));
                }
                let shape = Shape::from_polytope(self.polytope(item, label, Some(dims))?);
                Ok(Region { name: label.to_string(), shape })
            })
            .collect()
    }

    fn problem(&self, v: &Value) -> Result<Problem, SpecError> {
        if !v.is_object() {
            return Err(SpecError::new(
                SpecErrorKind::Json,
                0..self.src.len().min(1),
                "a problem instance must be a JSON object",
            ));
        }
        match self.field(v, "version", "the instance")?.as_u64() {
            Some(0) => {}
            _ => {
                return Err(self.error("version", "only version 0 problem instances are supported"))
            }
        }
        let workspace = self.polytope(self.field(v, "Y", "the instance")?, "Y", None)?;
        let dims = workspace.dims();
        let input = self.polytope(self.field(v, "U", "the instance")?, "U", Some(dims))?;
        let init = self.numbers(self.field(v, "Xinit", "the instance")?, "Xinit")?;
        if init.is_empty() || init.len() % dims != 0 {
            return Err(self.error("Xinit", format!("\"Xinit\" has {} entries, not a positive multiple of the output dimension {dims}", init.len())));
        }
        let period = match v.get("period") {
            None | Some(Value::Null) => None,
            Some(p) => match p.as_f64() {
                Some(p) if p > 0.0 && p.is_finite() => Some(p),
                _ => return Err(self.error("period", "\"period\" must be a positive number")),
            },
        };
        let regions = self.regions(self.field(v, "goals", "the instance")?, "goals", dims)?;
        let obstacles = match v.get("obstacles") {
            None => Vec::new(),
            Some(o) => self.regions(o, "obstacles", dims)?,
        };
        let mut seen = std::collections::HashSet::new();
        for r in regions.iter().chain(&obstacles) {
            if !seen.insert(&r.name) {
                return Err(SpecError::new(
                    SpecErrorKind::DuplicateName,
                    self.span_of(&r.name),
                    format!("label \"{}\" is used twice", r.name),
                ));
            }
        }
        let goal_names: Vec<String> = regions.iter().map(|r| r.name.clone()).collect();
        let obstacle_names: Vec<String> = obstacles.iter().map(|r| r.name.clone()).collect();
        Ok(Problem {
            dims,
            order: init.len() / dims,
            input: Shape::from_polytope(input),
            period,
            workspace: Shape::from_polytope(workspace),
            regions,
            obstacles,
            init,
            formula: ltl::surveillance(&goal_names, &obstacle_names),
            timed: vec![],
        })
    }
}

/// Writes a problem as a version-0 instance in dynamaestro's layout. The
/// format has no formula: the benchmark's is implied by the goals.
pub fn to_json(p: &Problem) -> String {
    let num = |x: f64| serde_json::to_string(&x).unwrap_or_else(|_| "null".into());
    let nums = |v: &[f64]| {
        format!(
            "[{}]",
            v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", ")
        )
    };
    let hk = |s: &Shape| {
        let poly = s.to_polytope();
        let rows: Vec<String> = poly.h.iter().map(|r| nums(r)).collect();
        format!("\"H\": [{}], \"K\": {}", rows.join(", "), nums(&poly.k))
    };
    let list = |regions: &[Region]| {
        let items: Vec<String> = regions
            .iter()
            .map(|r| {
                format!(
                    "{{ \"label\": {}, {} }}",
                    serde_json::Value::from(r.name.as_str()),
                    hk(&r.shape)
                )
            })
            .collect();
        format!("[{}]", items.join("\n, "))
    };
    let mut out = String::from("{\n\"version\": 0,\n");
    out.push_str(&format!("\"Xinit\": {},\n", nums(&p.init)));
    out.push_str(&format!("\"goals\": {},\n", list(&p.regions)));
    out.push_str(&format!("\"obstacles\": {},\n", list(&p.obstacles)));
    out.push_str(&format!("\"Y\": {{ {} }},\n", hk(&p.workspace)));
    out.push_str(&format!("\"U\": {{ {} }}", hk(&p.input)));
    if let Some(period) = p.period {
        out.push_str(&format!(",\n\"period\": {}", num(period)));
    }
    out.push_str("\n}\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const INSTANCE: &str = r#"{ "version": 0, "Xinit": [1, 2, 0, 0],
        "goals": [{ "label": "goal_0", "H": [[-1, 0], [1, 0], [0, -1], [0, 1]], "K": [4.44451, 5.36459, 0.452059, 1.0794] }],
        "obstacles": [],
        "Y": { "H": [[-1, 0], [1, 0], [0, -1], [0, 1]], "K": [10, 10, 10, 10] },
        "U": { "H": [[-1, 0], [1, 0], [0, -1], [0, 1]], "K": [1, 1, 1, 1] }, "period": 0.05 }"#;

    #[test]
    fn reads_boxes_and_the_benchmark_formula() {
        let p = from_json("i.json", INSTANCE).unwrap();
        assert_eq!((p.dims, p.order), (2, 2));
        let b = p.regions[0].shape.as_box().unwrap();
        assert_eq!(b.lo, vec![-4.44451, -0.452059]);
        assert_eq!(p.formula.to_string(), "G F goal_0");
        assert_eq!(from_json("again.json", &to_json(&p)).unwrap(), p);
    }

    #[test]
    fn rejects_bad_versions_and_lengths() {
        let e = from_json(
            "i.json",
            &INSTANCE.replace("\"version\": 0", "\"version\": 1"),
        )
        .unwrap_err();
        assert!(e.errors[0].message.contains("version 0"));
        let e = from_json("i.json", &INSTANCE.replace("[1, 2, 0, 0]", "[1, 2, 0]")).unwrap_err();
        assert!(e.errors[0].message.contains("multiple"));
        let e = from_json("i.json", &INSTANCE[..100]).unwrap_err();
        assert!(e.errors[0].message.contains("invalid JSON"));
    }
}
