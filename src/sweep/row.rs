//! Rows: one per run, the run index, the varied values, the error (empty when the run
//! succeeded), then the scene's `run --json` results flattened into columns.
//!
//! Flattening: an object's fields become `parent.field`, an array's entries `parent.0`,
//! `parent.1`, … (state vectors, `norm_at.0.t`, `controllers.0.name`), and an array of objects
//! also gets `parent.len` (the number of plans of an AUV mission varies from run to run). The
//! constant `scenario` and `scene` are left out (the summary names them). The columns are those
//! of the scene's own run (without the varied values): a run with a longer list keeps as many
//! entries as that run had, a shorter one leaves the rest empty. A result column named like a
//! varied one is prefixed `result.`.

use serde_json::Value as Json;

/// One cell of a row, as the CSV shows it.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// No value (a failed run's results, a list shorter than the reference run's).
    Empty,
    /// A number in its shortest round-trip text (`0.3`, `1e-7`, `20000`).
    Number(String),
    /// A boolean.
    Bool(bool),
    /// Text.
    Text(String),
}

impl Cell {
    /// A text cell; empty text is [`Cell::Empty`] (the CSV cannot tell them apart).
    pub fn text(s: String) -> Cell {
        if s.is_empty() {
            Cell::Empty
        } else {
            Cell::Text(s)
        }
    }

    /// The CSV field (empty for [`Cell::Empty`]).
    pub fn field(&self) -> &str {
        match self {
            Cell::Empty => "",
            Cell::Number(s) | Cell::Text(s) => s,
            Cell::Bool(true) => "true",
            Cell::Bool(false) => "false",
        }
    }

    /// The number this cell holds, when it holds one.
    pub fn number(&self) -> Option<f64> {
        match self {
            Cell::Number(s) => s.parse().ok(),
            _ => None,
        }
    }

    /// A cell of `ty` from a CSV field (the inverse of [`Cell::field`] for that type).
    pub fn from_field(field: &str, ty: ColumnType) -> Cell {
        if field.is_empty() {
            return Cell::Empty;
        }
        match ty {
            ColumnType::Index | ColumnType::Number if field.parse::<f64>().is_ok() => Cell::Number(field.to_string()),
            ColumnType::Bool if field == "true" => Cell::Bool(true),
            ColumnType::Bool if field == "false" => Cell::Bool(false),
            _ => Cell::Text(field.to_string()),
        }
    }
}

/// A column's type (Parquet: UInt64, Float64, Boolean, Utf8).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColumnType {
    /// The run index.
    Index,
    /// A number.
    Number,
    /// A boolean.
    Bool,
    /// Text (the error, a string result or a listed string value).
    Text,
}

/// A column: name and type.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Column {
    /// The header.
    pub name: String,
    /// The type.
    #[serde(rename = "type")]
    pub ty: ColumnType,
}

/// The columns of every row of a sweep.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Schema {
    /// All columns in order: `run`, the varied paths, `error`, the results.
    pub columns: Vec<Column>,
    /// Number of varied columns (after `run`).
    pub varied: usize,
    /// The flattened result keys the result columns hold, in column order (a result column's
    /// header differs from its key only when prefixed `result.`).
    pub result_keys: Vec<String>,
}

/// Name of the error column.
pub const ERROR_COLUMN: &str = "error";
/// Name of the run-index column.
pub const RUN_COLUMN: &str = "run";

impl Schema {
    /// The schema for `varied` columns and the results of a reference run.
    pub fn new(varied: &[(String, ColumnType)], reference: &Json) -> Schema {
        let mut columns = vec![Column { name: RUN_COLUMN.into(), ty: ColumnType::Index }];
        columns.extend(varied.iter().map(|(n, ty)| Column { name: n.clone(), ty: *ty }));
        columns.push(Column { name: ERROR_COLUMN.into(), ty: ColumnType::Text });
        let mut result_keys = Vec::new();
        for (key, cell) in flatten(reference) {
            let ty = match cell {
                Cell::Bool(_) => ColumnType::Bool,
                Cell::Text(_) => ColumnType::Text,
                Cell::Number(_) | Cell::Empty => ColumnType::Number,
            };
            let taken = columns.iter().any(|c| c.name == key);
            let name = if taken { format!("result.{key}") } else { key.clone() };
            columns.push(Column { name, ty });
            result_keys.push(key);
        }
        Schema { columns, varied: varied.len(), result_keys }
    }

    /// The column index of `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.name == name)
    }

    /// The CSV header line's fields.
    pub fn header(&self) -> Vec<&str> {
        self.columns.iter().map(|c| c.name.as_str()).collect()
    }

    /// The row of run `run` with `varied` cells and either results or an error.
    pub fn row(&self, run: usize, varied: Vec<Cell>, outcome: Result<&Json, &str>) -> Vec<Cell> {
        let mut row = Vec::with_capacity(self.columns.len());
        row.push(Cell::Number(run.to_string()));
        row.extend(varied);
        match outcome {
            Ok(results) => {
                row.push(Cell::Empty);
                let flat: std::collections::HashMap<String, Cell> = flatten(results).into_iter().collect();
                row.extend(self.result_keys.iter().map(|k| flat.get(k).cloned().unwrap_or(Cell::Empty)));
            }
            Err(e) => {
                row.push(Cell::text(one_line(e)));
                row.extend(self.result_keys.iter().map(|_| Cell::Empty));
            }
        }
        row
    }
}

/// An error message on one line (newlines become spaces).
fn one_line(e: &str) -> String {
    e.split(['\n', '\r']).map(str::trim).filter(|s| !s.is_empty()).collect::<Vec<_>>().join(" ")
}

/// The `run --json` object flattened to `(dotted key, cell)` pairs, in the object's order.
pub fn flatten(results: &Json) -> Vec<(String, Cell)> {
    fn walk(v: &Json, key: String, out: &mut Vec<(String, Cell)>) {
        match v {
            Json::Null => out.push((key, Cell::Empty)),
            Json::Bool(b) => out.push((key, Cell::Bool(*b))),
            Json::Number(n) => out.push((key, Cell::Number(n.to_string()))),
            Json::String(s) => out.push((key, Cell::text(one_line(s)))),
            Json::Array(items) => {
                if items.iter().any(Json::is_object) {
                    out.push((format!("{key}.len"), Cell::Number(items.len().to_string())));
                }
                for (i, item) in items.iter().enumerate() {
                    walk(item, format!("{key}.{i}"), out);
                }
            }
            Json::Object(m) => {
                for (k, item) in m {
                    walk(item, format!("{key}.{k}"), out);
                }
            }
        }
    }
    let mut out = Vec::new();
    if let Json::Object(m) = results {
        for (k, v) in m {
            if k != "scenario" && k != "scene" {
                walk(v, k.clone(), &mut out);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flattening_names_nested_fields_and_counts_lists_of_objects() {
        let j = serde_json::json!({
            "scenario": "x", "scene": "y", "steps": 20000, "t": 10.782,
            "final_state": [1e-7, -2.0], "cost": {"J": 2.5},
            "plans": [{"b4": 1.0, "kind": "optimal"}], "ok": true, "missing": null
        });
        let flat = flatten(&j);
        let keys: Vec<&str> = flat.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(
            keys,
            [
                "cost.J",
                "final_state.0",
                "final_state.1",
                "missing",
                "ok",
                "plans.len",
                "plans.0.b4",
                "plans.0.kind",
                "steps",
                "t"
            ]
        );
        assert_eq!(flat[1].1, Cell::Number("1e-7".into()));
        assert_eq!(flat[5].1, Cell::Number("1".into()));
        assert_eq!(flat[8].1, Cell::Number("20000".into()));
    }

    #[test]
    fn rows_follow_the_reference_schema() {
        let reference = serde_json::json!({"plans": [{"b4": 1.0}, {"b4": 2.0}], "initial_state": [0.0]});
        let schema = Schema::new(&[("initial_state.0".into(), ColumnType::Number)], &reference);
        assert_eq!(
            schema.header(),
            ["run", "initial_state.0", "error", "result.initial_state.0", "plans.len", "plans.0.b4", "plans.1.b4"]
        );
        let longer = serde_json::json!({"plans": [{"b4": 3.0}, {"b4": 4.0}, {"b4": 5.0}], "initial_state": [0.5]});
        let row = schema.row(7, vec![Cell::Number("0.5".into())], Ok(&longer));
        let texts: Vec<&str> = row.iter().map(Cell::field).collect();
        assert_eq!(texts, ["7", "0.5", "", "0.5", "3", "3.0", "4.0"]);
        let failed = schema.row(8, vec![Cell::Number("9.0".into())], Err("bad\nthing"));
        let texts: Vec<&str> = failed.iter().map(Cell::field).collect();
        assert_eq!(texts, ["8", "9.0", "bad thing", "", "", "", ""]);
    }

    #[test]
    fn fields_read_back_as_the_cells_written() {
        for (cell, ty) in [
            (Cell::Number("1e-7".into()), ColumnType::Number),
            (Cell::Bool(false), ColumnType::Bool),
            (Cell::Text("a, \"b\"".into()), ColumnType::Text),
            (Cell::Empty, ColumnType::Number),
            (Cell::Number("12".into()), ColumnType::Index),
        ] {
            assert_eq!(Cell::from_field(cell.field(), ty), cell);
        }
    }
}
