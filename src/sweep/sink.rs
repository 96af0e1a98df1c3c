//! Where rows go: [`RowSink`]s stream them to disk as they come (the CSV here, the Parquet in
//! [`super::parquet`]) or collect them (the Python binding). Files go through the one atomic
//! writer ([`crate::output::atomic::OutputFile`]): a reader sees the previous file or the whole
//! new one; a file left unfinished is removed.

use std::io::Write;
use std::path::Path;

use super::row::{Cell, Schema};
use super::SweepError;
use crate::output::atomic::OutputFile;

/// A consumer of a sweep's rows, in run order.
pub trait RowSink {
    /// Takes one row (as long as the schema).
    fn write_row(&mut self, row: &[Cell]) -> Result<(), SweepError>;
    /// Finishes: a file sink writes its end and renames its temporary into place.
    fn finish(self: Box<Self>) -> Result<(), SweepError>;
}

/// Rows as CSV: the schema's header, then one line per run (RFC 4180 quoting where needed).
pub struct CsvSink {
    writer: csv::Writer<OutputFile>,
}

impl CsvSink {
    /// Creates `path` (under a temporary until [`RowSink::finish`]) and writes the header.
    pub fn create(path: &Path, schema: &Schema) -> Result<CsvSink, SweepError> {
        let file = OutputFile::create(path)?;
        let mut writer = csv::WriterBuilder::new().has_headers(false).from_writer(file);
        writer.write_record(schema.header()).map_err(|e| csv_error(path, e))?;
        Ok(CsvSink { writer })
    }
}

fn csv_error(path: &Path, e: csv::Error) -> SweepError {
    let source = match e.into_kind() {
        csv::ErrorKind::Io(io) => io,
        other => std::io::Error::other(format!("{other:?}")),
    };
    SweepError::Output(crate::output::OutputError::Write { path: path.to_path_buf(), source })
}

impl RowSink for CsvSink {
    fn write_row(&mut self, row: &[Cell]) -> Result<(), SweepError> {
        let path = self.writer.get_ref().path().to_path_buf();
        self.writer.write_record(row.iter().map(Cell::field)).map_err(|e| csv_error(&path, e))
    }

    fn finish(self: Box<Self>) -> Result<(), SweepError> {
        let path = self.writer.get_ref().path().to_path_buf();
        let mut file = self.writer.into_inner().map_err(|e| {
            SweepError::Output(crate::output::OutputError::Write { path: path.clone(), source: e.into_error() })
        })?;
        file.flush().map_err(|e| file.error(e))?;
        Ok(file.commit()?)
    }
}

/// Rows kept in memory (tests, the Python binding).
#[derive(Debug, Default)]
pub struct MemorySink {
    /// The rows so far.
    pub rows: Vec<Vec<Cell>>,
}

impl RowSink for MemorySink {
    fn write_row(&mut self, row: &[Cell]) -> Result<(), SweepError> {
        self.rows.push(row.to_vec());
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<(), SweepError> {
        Ok(())
    }
}

impl RowSink for &mut MemorySink {
    fn write_row(&mut self, row: &[Cell]) -> Result<(), SweepError> {
        self.rows.push(row.to_vec());
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<(), SweepError> {
        Ok(())
    }
}
