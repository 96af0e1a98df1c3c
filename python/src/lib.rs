//! `nhsim._nhsim`: the native half of the `nhsim` Python package. A scene run and a sweep, over
//! the same scene files and code as the command line; `nhsim/__init__.py` turns the columns into
//! NumPy arrays and pyarrow tables. The GIL is released while scenes simulate; Ctrl-C stops a
//! sweep after the runs in progress (as on the command line).

use std::sync::atomic::{AtomicBool, Ordering};

use nhsim::output::interrupt::StopRequest;
use nhsim::scene::SceneSource;
use nhsim::sweep::cli::{spec_of, SweepArgs};
use nhsim::sweep::directory::{run_into_dir, DirOptions};
use nhsim::sweep::row::{Cell, ColumnType};
use nhsim::sweep::sink::{MemorySink, RowSink};
use nhsim::sweep::{prepare, SweepError};
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A sweep error as a Python exception: `ValueError` for bad input, `RuntimeError` otherwise.
fn sweep_err(e: SweepError) -> PyErr {
    if e.is_bad_input() {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

/// A Python value as TOML value text (`--set PATH=VALUE`'s VALUE).
fn toml_text(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if v.is_instance_of::<PyBool>() {
        Ok(v.extract::<bool>()?.to_string())
    } else if v.is_instance_of::<PyInt>() {
        Ok(v.extract::<i64>()?.to_string())
    } else if v.is_instance_of::<PyFloat>() {
        let x: f64 = v.extract()?;
        if !x.is_finite() {
            return Err(PyValueError::new_err(format!("{x} is not a finite number")));
        }
        Ok(format!("{x:?}"))
    } else if v.is_instance_of::<PyString>() {
        Ok(toml::Value::String(v.extract()?).to_string())
    } else if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        let items: Vec<String> = v.try_iter()?.map(|i| toml_text(&i?)).collect::<PyResult<_>>()?;
        Ok(format!("[{}]", items.join(", ")))
    } else {
        Err(PyTypeError::new_err(format!(
            "cannot set a scene value to {} (expected a bool, int, float, str or list)",
            v.get_type().name()?
        )))
    }
}

/// A Python value as TOML value text.
#[pyfunction]
fn toml_value(v: &Bound<'_, PyAny>) -> PyResult<String> {
    toml_text(v)
}

/// `{path: value}` as `PATH=VALUE` overrides.
#[pyfunction]
fn overrides(set: &Bound<'_, PyDict>) -> PyResult<Vec<String>> {
    set.iter().map(|(k, v)| Ok(format!("{}={}", k.extract::<String>()?, toml_text(&v)?))).collect()
}

/// Loads and simulates `scene` with `set` (`PATH=VALUE` strings): the column names (`t` first),
/// the columns as little-endian f64 bytes one after the other, the number of samples, and the
/// `run --json` object as JSON text.
#[pyfunction]
fn run(py: Python<'_>, scene: &str, set: Vec<String>) -> PyResult<(Vec<String>, Py<PyBytes>, usize, String)> {
    let source = SceneSource::resolve(scene).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let (names, bytes, n, json) = py
        .detach(move || -> Result<_, String> {
            let loaded = source.load(&set).map_err(|e| e.to_string())?;
            let run = loaded.scenario.run();
            let mut names = vec!["t".to_string()];
            names.extend(run.signals.iter().map(|s| s.name.clone()));
            let mut bytes = Vec::with_capacity(8 * run.t.len() * names.len());
            for col in std::iter::once(&run.t).chain(run.signals.iter().map(|s| &s.values)) {
                for x in col {
                    bytes.extend_from_slice(&x.to_le_bytes());
                }
            }
            Ok((names, bytes, run.t.len(), loaded.summary_json().to_string()))
        })
        .map_err(PyValueError::new_err)?;
    Ok((names, PyBytes::new(py, &bytes).unbind(), n, json))
}

/// A column's values as a Python list (`None` for empty cells).
fn column_list<'py>(py: Python<'py>, rows: &[Vec<Cell>], c: usize, ty: ColumnType) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for row in rows {
        let cell = Cell::from_field(row[c].field(), ty);
        match (ty, &cell) {
            (_, Cell::Empty) => list.append(py.None())?,
            (ColumnType::Index, c) => list.append(c.field().parse::<u64>().ok())?,
            (ColumnType::Number, c) => list.append(c.number())?,
            (ColumnType::Bool, Cell::Bool(b)) => list.append(*b)?,
            (ColumnType::Bool, _) => list.append(py.None())?,
            (ColumnType::Text, c) => list.append(c.field())?,
        }
    }
    Ok(list)
}

/// A sweep's rows by column: names, types (`index`, `number`, `bool`, `text`), one list each.
type Columns<'py> = (Vec<String>, Vec<String>, Vec<Bound<'py, PyList>>);

/// Runs a sweep (the arguments of `nhsim sweep`). With `out`, writes the sweep's directory as
/// the command line does and returns `None`; without, returns `(columns, types, values)`: the
/// column names, their types (`index`, `number`, `bool`, `text`) and one list per column.
#[pyfunction]
#[pyo3(signature = (scene, vary, runs=None, seed=0, set=Vec::new(), duration=None, shard=None, threads=None, success=None, out=None, resume=false))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    scene: String,
    vary: Vec<String>,
    runs: Option<usize>,
    seed: u64,
    set: Vec<String>,
    duration: Option<f64>,
    shard: Option<String>,
    threads: Option<usize>,
    success: Option<String>,
    out: Option<String>,
    resume: bool,
) -> PyResult<Option<Columns<'py>>> {
    let args = SweepArgs {
        scene,
        vary,
        runs,
        seed,
        out: out.clone().unwrap_or_default().into(),
        set,
        duration,
        shard,
        threads,
        success: success.clone(),
        resume,
        emit_slurm: None,
        sbatch: Vec::new(),
        plot: Vec::new(),
    };
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads: expected at least 1"));
    }
    let threads = threads.unwrap_or_else(nhsim::sweep::pool::available_threads);
    let prepared = py.detach(|| spec_of(&args).and_then(prepare)).map_err(sweep_err)?;
    if let Some(s) = &success {
        nhsim::sweep::Success::parse(s, &prepared.schema).map_err(sweep_err)?;
    }
    let stop = StopRequest::new();
    let interrupted = AtomicBool::new(false);
    // Every 32 rows the calling thread looks at Python's signals (Ctrl-C in a notebook).
    let watch = |k: usize| {
        if k % 32 == 0 && Python::attach(|py| py.check_signals()).is_err() {
            interrupted.store(true, Ordering::SeqCst);
            stop.raise(2);
        }
    };
    let rows = if let Some(dir) = out {
        let opts = DirOptions { out: dir.into(), resume, threads, success, progress: false };
        py.detach(|| run_into_dir(&prepared, &opts, &stop)).map_err(sweep_err)?;
        None
    } else {
        let mut mem = MemorySink::default();
        py.detach(|| {
            let mut sinks: Vec<Box<dyn RowSink + '_>> = vec![Box::new(&mut mem)];
            prepared.execute(prepared.range.start, threads, &mut sinks, &|| stop.requested(), &mut |r| watch(r))
        })
        .map_err(sweep_err)?;
        Some(mem.rows)
    };
    if interrupted.load(Ordering::SeqCst) {
        return Err(PyKeyboardInterrupt::new_err("the sweep was interrupted"));
    }
    let Some(rows) = rows else { return Ok(None) };
    let names = prepared.schema.columns.iter().map(|c| c.name.clone()).collect();
    let types = prepared
        .schema
        .columns
        .iter()
        .map(|c| {
            match c.ty {
                ColumnType::Index => "index",
                ColumnType::Number => "number",
                ColumnType::Bool => "bool",
                ColumnType::Text => "text",
            }
            .to_string()
        })
        .collect();
    let columns = (0..prepared.schema.columns.len())
        .map(|c| column_list(py, &rows, c, prepared.schema.columns[c].ty))
        .collect::<PyResult<_>>()?;
    Ok(Some((names, types, columns)))
}

/// The names of the scenes shipped with nhsim.
#[pyfunction]
fn shipped_scenes() -> Vec<String> {
    nhsim::scene::SHIPPED.iter().map(|s| s.name.to_string()).collect()
}

/// The native module.
#[pymodule]
fn _nhsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(overrides, m)?)?;
    m.add_function(wrap_pyfunction!(toml_value, m)?)?;
    m.add_function(wrap_pyfunction!(shipped_scenes, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
