//! Heightmap goals: a 2D matrix of non-negative tower heights and the project's `.txt` format.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::Serialize;
use thiserror::Error;

/// A goal structure as a matrix of tower heights: `x` is the row index, `y` the column index.
///
/// Invariants: at least one row and one column, every row of the same length. Build one with
/// [`Heightmap::parse`], [`Heightmap::from_file`] or [`Heightmap::from_rows`].
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
pub struct Heightmap {
    rows: usize,
    cols: usize,
    heights: Vec<u32>,
}

/// What is wrong with one line of a heightmap file.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
pub enum ParseProblem {
    /// The line has a different number of columns than the first row.
    #[error("ragged row: {found} columns where the first row has {expected}")]
    Ragged {
        /// Columns of the first row.
        expected: usize,
        /// Columns of this row.
        found: usize,
    },
    /// A token is not an integer.
    #[error("column {column}: `{token}` is not an integer")]
    NotAnInteger {
        /// 1-based column of the token.
        column: usize,
        /// The offending token.
        token: String,
    },
    /// A token is a negative integer.
    #[error("column {column}: `{token}` is negative (heights are non-negative)")]
    Negative {
        /// 1-based column of the token.
        column: usize,
        /// The offending token.
        token: String,
    },
    /// A token does not fit a 32-bit height.
    #[error("column {column}: `{token}` is too large for a height")]
    TooLarge {
        /// 1-based column of the token.
        column: usize,
        /// The offending token.
        token: String,
    },
}

/// Why a heightmap could not be read or built. Every variant names the source (file or `<text>`).
#[derive(Debug, Error)]
pub enum HeightmapError {
    /// The file could not be read.
    #[error("{}: cannot read the heightmap: {source}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A line is malformed.
    #[error("{}:{line}: {problem}", label(.file))]
    Line {
        /// The file, `None` for text given directly.
        file: Option<PathBuf>,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        problem: ParseProblem,
    },
    /// There is no row at all (the text is empty or only blank lines), or rows without columns.
    #[error("{}: empty heightmap (no rows of heights)", label(.file))]
    Empty {
        /// The file, `None` for text given directly.
        file: Option<PathBuf>,
    },
}

fn label(file: &Option<PathBuf>) -> String {
    file.as_deref()
        .map_or_else(|| "<text>".to_owned(), |p| p.display().to_string())
}

impl Heightmap {
    /// Parses the `.txt` format: one line per `x`, whitespace-separated non-negative integers, one
    /// per `y`. Blank lines are skipped; line numbers in errors count every line of the text.
    pub fn parse(text: &str) -> Result<Self, HeightmapError> {
        Self::parse_inner(text, None)
    }

    /// Reads and parses a heightmap file; errors name the file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, HeightmapError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| HeightmapError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse_inner(&text, Some(path.to_path_buf()))
    }

    fn parse_inner(text: &str, file: Option<PathBuf>) -> Result<Self, HeightmapError> {
        let mut heights = Vec::new();
        let mut rows = 0usize;
        let mut cols = 0usize;
        for (index, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let fail = |problem| HeightmapError::Line {
                file: file.clone(),
                line: index + 1,
                problem,
            };
            let mut found = 0usize;
            for (col, token) in line.split_whitespace().enumerate() {
                heights.push(parse_height(token, col + 1).map_err(fail)?);
                found += 1;
            }
            if rows == 0 {
                cols = found;
            } else if found != cols {
                return Err(fail(ParseProblem::Ragged {
                    expected: cols,
                    found,
                }));
            }
            rows += 1;
        }
        if rows == 0 || cols == 0 {
            return Err(HeightmapError::Empty { file });
        }
        Ok(Self {
            rows,
            cols,
            heights,
        })
    }

    /// Builds a heightmap from rows (one per `x`). Errors: no row or no column (`Empty`), rows of
    /// different lengths (`Line` with a 1-based row number as the line).
    pub fn from_rows(rows: &[Vec<u32>]) -> Result<Self, HeightmapError> {
        let cols = rows.first().map_or(0, Vec::len);
        if cols == 0 {
            return Err(HeightmapError::Empty { file: None });
        }
        let mut heights = Vec::with_capacity(rows.len() * cols);
        for (x, row) in rows.iter().enumerate() {
            if row.len() != cols {
                return Err(HeightmapError::Line {
                    file: None,
                    line: x + 1,
                    problem: ParseProblem::Ragged {
                        expected: cols,
                        found: row.len(),
                    },
                });
            }
            heights.extend_from_slice(row);
        }
        Ok(Self {
            rows: rows.len(),
            cols,
            heights,
        })
    }

    /// Number of rows (the extent along `x`).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns (the extent along `y`).
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Height of the tower at `(x, y)`, `None` outside the matrix.
    pub fn get(&self, x: usize, y: usize) -> Option<u32> {
        (x < self.rows && y < self.cols).then(|| self.heights[x * self.cols + y])
    }

    /// Height at signed coordinates `(x, y)`, `None` outside the matrix.
    pub fn get_signed(&self, x: i64, y: i64) -> Option<u32> {
        match (usize::try_from(x), usize::try_from(y)) {
            (Ok(x), Ok(y)) => self.get(x, y),
            _ => None,
        }
    }

    /// Height at signed coordinates `(x, y)`: 0 outside the matrix (the ground).
    pub fn height_or_ground(&self, x: i64, y: i64) -> u32 {
        self.get_signed(x, y).unwrap_or(0)
    }

    /// All heights, row-major (`x` major).
    pub fn heights(&self) -> &[u32] {
        &self.heights
    }

    /// The tallest tower (0 for an all-ground goal).
    pub fn max_height(&self) -> u32 {
        self.heights.iter().copied().max().unwrap_or(0)
    }

    /// Number of blocks in the goal (the sum of heights).
    pub fn total_blocks(&self) -> u64 {
        self.heights.iter().map(|&h| u64::from(h)).sum()
    }
}

fn parse_height(token: &str, column: usize) -> Result<u32, ParseProblem> {
    let (negative, body) = match token.strip_prefix('-') {
        Some(body) => (true, body),
        None => (false, token.strip_prefix('+').unwrap_or(token)),
    };
    if body.is_empty() || !body.bytes().all(|b| b.is_ascii_digit()) {
        return Err(ParseProblem::NotAnInteger {
            column,
            token: token.to_owned(),
        });
    }
    if negative {
        if body.bytes().all(|b| b == b'0') {
            return Ok(0);
        }
        return Err(ParseProblem::Negative {
            column,
            token: token.to_owned(),
        });
    }
    body.parse::<u32>().map_err(|_| ParseProblem::TooLarge {
        column,
        token: token.to_owned(),
    })
}

impl fmt::Display for Heightmap {
    /// Writes the `.txt` format (one line per row, heights separated by one space).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for row in self.heights.chunks(self.cols) {
            let mut first = true;
            for h in row {
                if !first {
                    f.write_str(" ")?;
                }
                first = false;
                write!(f, "{h}")?;
            }
            f.write_str("\n")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_rows_and_skips_blank_lines() {
        let map = Heightmap::parse("0 1 2\n\n3  4\t5\n").unwrap();
        assert_eq!((map.rows(), map.cols()), (2, 3));
        assert_eq!(map.get(1, 2), Some(5));
        assert_eq!(map.get(0, 1), Some(1));
        assert_eq!(map.get(2, 0), None);
        assert_eq!(map.max_height(), 5);
        assert_eq!(map.total_blocks(), 15);
        assert_eq!(map.to_string(), "0 1 2\n3 4 5\n");
        assert_eq!(Heightmap::parse(&map.to_string()).unwrap(), map);
    }

    #[test]
    fn reports_ragged_rows_with_line_number() {
        let err = Heightmap::parse("1 2\n\n3\n").unwrap_err();
        match &err {
            HeightmapError::Line { line, problem, .. } => {
                assert_eq!(*line, 3);
                assert_eq!(
                    *problem,
                    ParseProblem::Ragged {
                        expected: 2,
                        found: 1
                    }
                );
            }
            other => panic!("unexpected {other:?}"),
        }
        assert_eq!(
            err.to_string(),
            "<text>:3: ragged row: 1 columns where the first row has 2"
        );
    }

    #[test]
    fn reports_bad_tokens() {
        let cases = [
            ("1 x", "column 2: `x` is not an integer"),
            ("1 2.5", "column 2: `2.5` is not an integer"),
            (
                "-1 2",
                "column 1: `-1` is negative (heights are non-negative)",
            ),
            (
                "1 99999999999",
                "column 2: `99999999999` is too large for a height",
            ),
            ("1 -", "column 2: `-` is not an integer"),
        ];
        for (text, message) in cases {
            let err = Heightmap::parse(text).unwrap_err();
            assert_eq!(err.to_string(), format!("<text>:1: {message}"), "{text}");
        }
        assert_eq!(Heightmap::parse("-0 +3").unwrap().heights(), &[0, 3]);
    }

    #[test]
    fn reports_empty_input() {
        for text in ["", "\n  \n"] {
            assert!(matches!(
                Heightmap::parse(text),
                Err(HeightmapError::Empty { file: None })
            ));
        }
        assert!(matches!(
            Heightmap::from_rows(&[]),
            Err(HeightmapError::Empty { .. })
        ));
        assert!(matches!(
            Heightmap::from_rows(&[vec![1, 2], vec![3]]),
            Err(HeightmapError::Line { line: 2, .. })
        ));
    }

    #[test]
    fn file_errors_name_the_file() {
        let dir = std::env::temp_dir().join(format!("macc-tree-hm-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bad.txt");
        std::fs::write(&path, "0 0\n0 -2\n").unwrap();
        let err = Heightmap::from_file(&path).unwrap_err();
        let text = err.to_string();
        assert!(
            text.starts_with(&format!("{}:2: column 2", path.display())),
            "{text}"
        );
        let good = dir.join("good.txt");
        std::fs::write(&good, "0 3\n1 0\n").unwrap();
        assert_eq!(Heightmap::from_file(&good).unwrap().get(0, 1), Some(3));
        let missing = dir.join("missing.txt");
        let err = Heightmap::from_file(&missing).unwrap_err();
        assert!(matches!(err, HeightmapError::Io { .. }));
        assert!(err.to_string().contains("missing.txt"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
