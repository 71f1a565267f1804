//! The reader of the shipped CSV files: a header line, comma-separated cells, no quoting.

use crate::error::{Error, Result};
use crate::units::Unit;

/// A comma-separated table with a header line (no quoting: the shipped files need none).
pub(super) struct Table<'a> {
    name: &'static str,
    header: Vec<&'a str>,
    rows: Vec<(usize, Vec<&'a str>)>,
}

impl<'a> Table<'a> {
    pub(super) fn parse(name: &'static str, text: &'a str) -> Result<Self> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
            .filter(|(_, l)| !l.trim().is_empty());
        let Some((_, header)) = lines.next() else {
            return Err(Error::Data { name, message: "empty file".into() });
        };
        let header: Vec<&str> = header.split(',').map(str::trim).collect();
        let mut rows = Vec::new();
        for (number, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != header.len() {
                return Err(Error::Data {
                    name,
                    message: format!("line {number}: {} cells, the header has {}", cells.len(), header.len()),
                });
            }
            rows.push((number, cells));
        }
        Ok(Self { name, header, rows })
    }

    pub(super) fn rows(&self) -> impl Iterator<Item = Row<'_>> {
        self.rows.iter().map(move |(line, cells)| Row { table: self, line: *line, cells })
    }
}

pub(super) struct Row<'t> {
    table: &'t Table<'t>,
    line: usize,
    cells: &'t [&'t str],
}

impl<'t> Row<'t> {
    pub(super) fn error(&self, message: String) -> Error {
        Error::Data { name: self.table.name, message: format!("line {}: {message}", self.line) }
    }

    pub(super) fn text(&self, column: &str) -> Result<&'t str> {
        match self.table.header.iter().position(|h| *h == column) {
            // Every row has as many cells as the header (checked in `Table::parse`).
            Some(i) => Ok(self.cells[i]),
            None => Err(Error::Data { name: self.table.name, message: format!("no column {column:?}") }),
        }
    }

    /// The cell of `column` in SI, `None` when empty.
    pub(super) fn optional(&self, column: &str, unit: Unit) -> Result<Option<f64>> {
        let cell = self.text(column)?;
        if cell.is_empty() {
            return Ok(None);
        }
        match unit.parse_to_si(cell) {
            Some(v) => Ok(Some(v)),
            None => Err(self.error(format!("{column} = {cell:?} is not a number"))),
        }
    }

    /// The cell of `column` in SI, which must not be empty.
    pub(super) fn number(&self, column: &str, unit: Unit) -> Result<f64> {
        self.optional(column, unit)?
            .ok_or_else(|| self.error(format!("{column} is empty: a value is required")))
    }
}
