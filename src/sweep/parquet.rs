//! Rows as Parquet (feature `parquet`): one column per schema column, `run` as UInt64, numbers
//! as Float64, booleans, text as UTF-8, every column nullable; snappy pages.
//!
//! Each cell is converted from its CSV text ([`Cell::from_field`]), so the Parquet of a sweep
//! and the Parquet rebuilt from its CSV (by `--resume` and `sweep-merge`) hold the same values;
//! rows go to the encoder in batches of [`BATCH_ROWS`] counted from the file's first row and row
//! groups hold [`ROW_GROUP_ROWS`], so the same rows give the same bytes however they arrived.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{BooleanBuilder, Float64Builder, StringBuilder, UInt64Builder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema as ArrowSchema};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;

use super::row::{Cell, ColumnType, Schema};
use super::sink::RowSink;
use super::SweepError;
use crate::output::atomic::OutputFile;

/// Rows per batch handed to the encoder.
pub const BATCH_ROWS: usize = 4096;
/// Rows per row group (bounds the encoder's memory).
pub const ROW_GROUP_ROWS: usize = 65_536;

/// One column being filled.
enum Builder {
    Index(UInt64Builder),
    Number(Float64Builder),
    Bool(BooleanBuilder),
    Text(StringBuilder),
}

impl Builder {
    fn new(ty: ColumnType) -> Builder {
        match ty {
            ColumnType::Index => Builder::Index(UInt64Builder::with_capacity(BATCH_ROWS)),
            ColumnType::Number => Builder::Number(Float64Builder::with_capacity(BATCH_ROWS)),
            ColumnType::Bool => Builder::Bool(BooleanBuilder::with_capacity(BATCH_ROWS)),
            ColumnType::Text => Builder::Text(StringBuilder::new()),
        }
    }

    fn push(&mut self, cell: &Cell) {
        match self {
            Builder::Index(b) => b.append_option(cell.field().parse::<u64>().ok()),
            Builder::Number(b) => b.append_option(cell.number()),
            Builder::Bool(b) => b.append_option(match cell {
                Cell::Bool(v) => Some(*v),
                _ => None,
            }),
            Builder::Text(b) => b.append_option(match cell {
                Cell::Empty => None,
                c => Some(c.field()),
            }),
        }
    }

    fn finish(&mut self) -> ArrayRef {
        match self {
            Builder::Index(b) => Arc::new(b.finish()),
            Builder::Number(b) => Arc::new(b.finish()),
            Builder::Bool(b) => Arc::new(b.finish()),
            Builder::Text(b) => Arc::new(b.finish()),
        }
    }
}

/// A Parquet file of rows, streamed: at most a row group is held before it is encoded.
pub struct ParquetSink {
    path: PathBuf,
    types: Vec<ColumnType>,
    schema: Arc<ArrowSchema>,
    builders: Vec<Builder>,
    buffered: usize,
    writer: ArrowWriter<OutputFile>,
}

impl ParquetSink {
    /// Creates `path` (under a temporary until [`RowSink::finish`]).
    pub fn create(path: &Path, schema: &Schema) -> Result<ParquetSink, SweepError> {
        let fields: Vec<Field> = schema
            .columns
            .iter()
            .map(|c| {
                let ty = match c.ty {
                    ColumnType::Index => DataType::UInt64,
                    ColumnType::Number => DataType::Float64,
                    ColumnType::Bool => DataType::Boolean,
                    ColumnType::Text => DataType::Utf8,
                };
                Field::new(c.name.clone(), ty, true)
            })
            .collect();
        let arrow = Arc::new(ArrowSchema::new(fields));
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
            .build();
        let file = OutputFile::create(path)?;
        let writer = ArrowWriter::try_new(file, arrow.clone(), Some(props)).map_err(|e| parquet_error(path, e))?;
        let types: Vec<ColumnType> = schema.columns.iter().map(|c| c.ty).collect();
        Ok(ParquetSink {
            path: path.to_path_buf(),
            builders: types.iter().map(|&t| Builder::new(t)).collect(),
            types,
            schema: arrow,
            buffered: 0,
            writer,
        })
    }

    fn flush_batch(&mut self) -> Result<(), SweepError> {
        if self.buffered == 0 {
            return Ok(());
        }
        let columns: Vec<ArrayRef> = self.builders.iter_mut().map(Builder::finish).collect();
        let batch = RecordBatch::try_new(self.schema.clone(), columns).map_err(|e| parquet_error(&self.path, e))?;
        self.writer.write(&batch).map_err(|e| parquet_error(&self.path, e))?;
        self.buffered = 0;
        Ok(())
    }
}

fn parquet_error(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Parquet { path: path.to_path_buf(), message: e.to_string() }
}

impl RowSink for ParquetSink {
    fn write_row(&mut self, row: &[Cell]) -> Result<(), SweepError> {
        for ((b, cell), &ty) in self.builders.iter_mut().zip(row).zip(&self.types) {
            b.push(&Cell::from_field(cell.field(), ty));
        }
        self.buffered += 1;
        if self.buffered == BATCH_ROWS {
            self.flush_batch()?;
        }
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<(), SweepError> {
        self.flush_batch()?;
        let ParquetSink { path, writer, .. } = *self;
        let file = writer.into_inner().map_err(|e| parquet_error(&path, e))?;
        Ok(file.commit()?)
    }
}
