//! Tables printed on the terminal (aligned columns) and written into Markdown files, from the
//! same cells, so the terminal and the report never disagree.

use std::fmt::Write as _;

/// How a column lines up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// Flush left.
    Left,
    /// Flush right.
    Right,
}

/// A header and rows of text cells.
#[derive(Debug, Clone)]
pub struct TextTable {
    columns: Vec<(String, Align)>,
    rows: Vec<Vec<String>>,
}

impl TextTable {
    /// A table of these columns (title, alignment).
    pub fn new(columns: &[(&str, Align)]) -> Self {
        Self {
            columns: columns.iter().map(|(n, a)| ((*n).to_owned(), *a)).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row; missing cells are left empty, extra ones dropped.
    pub fn row(&mut self, mut cells: Vec<String>) {
        cells.resize(self.columns.len(), String::new());
        self.rows.push(cells);
    }

    /// Columns padded to their widest cell, two spaces apart.
    pub fn aligned(&self) -> String {
        let widths: Vec<usize> = (0..self.columns.len())
            .map(|i| {
                self.rows
                    .iter()
                    .map(|r| r[i].chars().count())
                    .chain([self.columns[i].0.chars().count()])
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let line = |cells: Vec<&str>| {
            let mut out = String::new();
            for (i, cell) in cells.iter().enumerate() {
                let pad = widths[i] - cell.chars().count();
                let (before, after) = match self.columns[i].1 {
                    Align::Left => (0, pad),
                    Align::Right => (pad, 0),
                };
                let gap = if i == 0 { "" } else { "  " };
                let _ = write!(
                    out,
                    "{gap}{}{cell}{}",
                    " ".repeat(before),
                    " ".repeat(after)
                );
            }
            out.trim_end().to_owned() + "\n"
        };
        let mut out = line(self.columns.iter().map(|c| c.0.as_str()).collect());
        for r in &self.rows {
            out.push_str(&line(r.iter().map(String::as_str).collect()));
        }
        out
    }

    /// A GitHub-flavoured Markdown table.
    pub fn markdown(&self) -> String {
        let mut out = String::new();
        let names: Vec<&str> = self.columns.iter().map(|c| c.0.as_str()).collect();
        let _ = writeln!(out, "| {} |", names.join(" | "));
        let rule: Vec<&str> = self
            .columns
            .iter()
            .map(|c| match c.1 {
                Align::Left => "---",
                Align::Right => "---:",
            })
            .collect();
        let _ = writeln!(out, "|{}|", rule.join("|"));
        for r in &self.rows {
            let _ = writeln!(out, "| {} |", r.join(" | "));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_cells_make_both_tables() {
        let mut t = TextTable::new(&[("stage", Align::Left), ("p50 us", Align::Right)]);
        t.row(vec!["hop".into(), "1.5".into()]);
        t.row(vec!["stage/gpis".into(), "120.0".into()]);
        assert_eq!(
            t.aligned(),
            "stage       p50 us\nhop            1.5\nstage/gpis   120.0\n"
        );
        assert_eq!(
            t.markdown(),
            "| stage | p50 us |\n|---|---:|\n| hop | 1.5 |\n| stage/gpis | 120.0 |\n"
        );
    }
}
