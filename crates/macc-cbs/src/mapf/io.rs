//! MovingAI `.map` and `.scen` files.

use std::path::Path;

use super::{Cell, Grid, MapfError, MapfInstance};

/// One agent line of a `.scen` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenEntry {
    /// The 1-based line number in the file.
    pub line: usize,
    /// The bucket column.
    pub bucket: u32,
    /// The map file name column.
    pub map: String,
    /// The map width column.
    pub width: u32,
    /// The map height column.
    pub height: u32,
    /// The start cell.
    pub start: Cell,
    /// The goal cell.
    pub goal: Cell,
    /// The single-agent optimal length column (octile distance, not a MAPF cost).
    pub optimal_length: f64,
}

fn read(path: &Path) -> Result<String, MapfError> {
    std::fs::read_to_string(path).map_err(|source| MapfError::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn parse_err(path: &Path, line: usize, problem: impl Into<String>) -> MapfError {
    MapfError::Parse {
        path: path.to_path_buf(),
        line,
        problem: problem.into(),
    }
}

/// Reads a MovingAI `.map` file: a `type` line, `height N` and `width N` (either order), `map`,
/// then one row per y. Only `.` is free; `@ O T S W G` are blocked; any other character is an
/// error.
pub fn read_map(path: &Path) -> Result<Grid, MapfError> {
    parse_map(path, &read(path)?)
}

fn parse_map(path: &Path, text: &str) -> Result<Grid, MapfError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    let eof_line = text.lines().count() + 1;
    let mut next_header = |what: &str| {
        lines.next().ok_or_else(|| {
            parse_err(
                path,
                eof_line,
                format!("unexpected end of file, expected {what}"),
            )
        })
    };
    let (n, first) = next_header("`type`")?;
    if first.split_whitespace().next() != Some("type") {
        return Err(parse_err(
            path,
            n,
            format!("expected `type ...`, found {first:?}"),
        ));
    }
    let (mut width, mut height) = (None, None);
    for _ in 0..2 {
        let (n, line) = next_header("`height N` or `width N`")?;
        let mut words = line.split_whitespace();
        let key = words.next();
        let value = words.next().and_then(|v| v.parse::<u32>().ok());
        let (Some(value), None) = (value, words.next()) else {
            return Err(parse_err(
                path,
                n,
                format!("expected `height N` or `width N`, found {line:?}"),
            ));
        };
        let slot = match key {
            Some("height") => &mut height,
            Some("width") => &mut width,
            _ => {
                return Err(parse_err(
                    path,
                    n,
                    format!("expected `height N` or `width N`, found {line:?}"),
                ));
            }
        };
        if slot.replace(value).is_some() {
            return Err(parse_err(path, n, format!("duplicate header {line:?}")));
        }
    }
    let (Some(width), Some(height)) = (width, height) else {
        return Err(parse_err(path, 3, "missing `height` or `width` header"));
    };
    let (n, line) = next_header("`map`")?;
    if line.trim() != "map" {
        return Err(parse_err(
            path,
            n,
            format!("expected `map`, found {line:?}"),
        ));
    }
    let cells = u64::from(width) * u64::from(height);
    if cells > 1 << 28 {
        return Err(parse_err(
            path,
            n,
            format!("map of {width}x{height} cells is too large"),
        ));
    }
    let mut free = Vec::with_capacity(cells as usize);
    let mut rows = 0u32;
    for (n, line) in lines {
        if rows == height {
            if line.trim().is_empty() {
                continue;
            }
            return Err(parse_err(
                path,
                n,
                format!("more than the {height} rows of the header"),
            ));
        }
        if line.chars().count() != width as usize {
            return Err(parse_err(
                path,
                n,
                format!("row has {} cells, expected {width}", line.chars().count()),
            ));
        }
        for (x, c) in line.chars().enumerate() {
            match c {
                '.' => free.push(true),
                '@' | 'O' | 'T' | 'S' | 'W' | 'G' => free.push(false),
                other => {
                    return Err(parse_err(
                        path,
                        n,
                        format!("unknown terrain {other:?} in column {x}"),
                    ));
                }
            }
        }
        rows += 1;
    }
    if rows != height {
        return Err(parse_err(
            path,
            text.lines().count(),
            format!("{rows} rows, expected {height}"),
        ));
    }
    Ok(Grid {
        width,
        height,
        free,
    })
}

/// Reads a MovingAI `.scen` file: `version 1`, then one tab-separated line per agent
/// `bucket map width height start_x start_y goal_x goal_y optimal_length`. Blank lines are skipped.
pub fn read_scen(path: &Path) -> Result<Vec<ScenEntry>, MapfError> {
    parse_scen(path, &read(path)?)
}

fn parse_scen(path: &Path, text: &str) -> Result<Vec<ScenEntry>, MapfError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')));
    match lines.next() {
        Some((_, l)) if l.split_whitespace().eq(["version", "1"]) => {}
        Some((n, l)) => {
            return Err(parse_err(
                path,
                n,
                format!("expected `version 1`, found {l:?}"),
            ));
        }
        None => return Err(parse_err(path, 1, "empty file, expected `version 1`")),
    }
    let mut entries = Vec::new();
    for (n, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() != 9 {
            return Err(parse_err(
                path,
                n,
                format!("expected 9 tab-separated fields, found {}", fields.len()),
            ));
        }
        let num = |i: usize, name: &str| {
            fields[i].trim().parse::<u32>().map_err(|_| {
                parse_err(
                    path,
                    n,
                    format!("{name} {:?} is not a non-negative integer", fields[i]),
                )
            })
        };
        let optimal_length = fields[8].trim().parse::<f64>().map_err(|_| {
            parse_err(
                path,
                n,
                format!("optimal_length {:?} is not a number", fields[8]),
            )
        })?;
        entries.push(ScenEntry {
            line: n,
            bucket: num(0, "bucket")?,
            map: fields[1].to_string(),
            width: num(2, "width")?,
            height: num(3, "height")?,
            start: Cell::new(num(4, "start_x")?, num(5, "start_y")?),
            goal: Cell::new(num(6, "goal_x")?, num(7, "goal_y")?),
            optimal_length,
        });
    }
    Ok(entries)
}

/// Loads the instance made of the map and the first `agents` agents of the scenario.
///
/// Errors name the file and line: unreadable or malformed files, a scenario whose width and height
/// differ from the map's, more agents requested than the scenario has, a start or goal outside
/// the map or on an obstacle, two agents sharing a start.
pub fn load_instance(map: &Path, scen: &Path, agents: usize) -> Result<MapfInstance, MapfError> {
    let grid = read_map(map)?;
    let entries = read_scen(scen)?;
    if agents > entries.len() {
        return Err(MapfError::NotEnoughAgents {
            path: scen.to_path_buf(),
            requested: agents,
            available: entries.len(),
        });
    }
    let entries = &entries[..agents];
    for e in entries {
        if (e.width, e.height) != (grid.width(), grid.height()) {
            return Err(parse_err(
                scen,
                e.line,
                format!(
                    "scenario says the map is {}x{} but {} is {}x{}",
                    e.width,
                    e.height,
                    map.display(),
                    grid.width(),
                    grid.height()
                ),
            ));
        }
    }
    let pairs: Vec<(Cell, Cell)> = entries.iter().map(|e| (e.start, e.goal)).collect();
    MapfInstance::new(grid, &pairs).map_err(|source| {
        let agent = match &source {
            super::InstanceError::OutOfGrid { agent, .. }
            | super::InstanceError::OnObstacle { agent, .. } => *agent,
            super::InstanceError::SharedStart { second, .. } => *second,
            super::InstanceError::GridSize { .. } | super::InstanceError::TooManyAgents { .. } => 0,
        };
        MapfError::BadAgent {
            path: scen.to_path_buf(),
            line: entries[agent].line,
            source,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("t.map")
    }

    #[test]
    fn parses_a_small_map() {
        let g = parse_map(p(), "type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n").unwrap();
        assert_eq!((g.width(), g.height()), (3, 2));
        assert!(g.is_free(Cell::new(0, 0)));
        assert!(!g.is_free(Cell::new(1, 0)));
        assert_eq!(g.free_cells(), 5);
    }

    #[test]
    fn map_errors_name_the_line() {
        let cases = [
            ("", "t.map:1: unexpected end"),
            ("typo octile\n", "t.map:1:"),
            ("type octile\nheight x\n", "t.map:2:"),
            ("type octile\nheight 2\nwidth 3\nmop\n", "t.map:4:"),
            (
                "type octile\nheight 2\nwidth 3\nmap\n..\n",
                "t.map:5: row has 2 cells",
            ),
            (
                "type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n",
                "t.map:6: unknown terrain",
            ),
            (
                "type octile\nheight 2\nwidth 3\nmap\n...\n",
                "1 rows, expected 2",
            ),
            (
                "type octile\nheight 1\nwidth 3\nmap\n...\n...\n",
                "t.map:6: more than",
            ),
        ];
        for (text, want) in cases {
            let err = parse_map(p(), text).unwrap_err().to_string();
            assert!(err.contains(want), "{text:?}: {err} lacks {want:?}");
        }
    }

    #[test]
    fn scen_errors_name_the_line() {
        let good = "1\tm.map\t3\t2\t0\t0\t2\t1\t3.0";
        let s = Path::new("t.scen");
        assert_eq!(
            parse_scen(s, &format!("version 1\n{good}\n"))
                .unwrap()
                .len(),
            1
        );
        let cases = [
            (String::new(), "t.scen:1: empty"),
            ("version 2\n".to_string(), "t.scen:1: expected `version 1`"),
            (
                format!("version 1\n{good}\n1\tm.map\t3\n"),
                "t.scen:3: expected 9",
            ),
            (
                "version 1\n1\tm.map\t3\t2\t-1\t0\t2\t1\t3.0\n".to_string(),
                "t.scen:2: start_x",
            ),
            (
                "version 1\n1\tm.map\t3\t2\t0\t0\t2\t1\tabc\n".to_string(),
                "t.scen:2: optimal_length",
            ),
        ];
        for (text, want) in cases {
            let err = parse_scen(s, &text).unwrap_err().to_string();
            assert!(err.contains(want), "{text:?}: {err} lacks {want:?}");
        }
    }
}
