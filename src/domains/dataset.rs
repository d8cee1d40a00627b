//! Reading a transitions CSV (as [`super::collect::to_csv`] writes it) into typed rows,
//! with errors that name `file:line:col`. The learner reads its data through this.
//!
//! The given skills' names come from `skills.txt` beside the CSV (one per line): the
//! robot knows which skills it was given, and a row naming another is an error.

use std::fmt;
use std::path::{Path, PathBuf};

/// An image file beyond this size is refused (a 120 x 72 camera image is a few KB).
pub const MAX_IMAGE_BYTES: u64 = 16 << 20;

/// A transitions file is read whole; beyond this size it is refused.
pub const MAX_CSV_BYTES: u64 = 256 << 20;

/// One sensor reading of a row.
#[derive(Clone, Debug, PartialEq)]
pub enum Observation {
    /// The continuous state.
    State(Vec<f64>),
    /// A camera image: its path (the CSV's folder joined with the cell).
    Image(PathBuf),
}

/// One row.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    /// Episode number.
    pub episode: u64,
    /// Step within the episode.
    pub step: u64,
    /// Before the skill.
    pub pre: Observation,
    /// The skill (index into [`Transitions::skills`]).
    pub skill: usize,
    /// After the skill.
    pub post: Observation,
    /// The skills the oracle allowed before it (indices into [`Transitions::skills`]).
    pub executable: Vec<usize>,
}

/// A whole transitions file.
#[derive(Clone, Debug, PartialEq)]
pub struct Transitions {
    /// The state variables (from the `pre_` columns); `["image"]` for camera data.
    pub state_variables: Vec<String>,
    /// Whether the readings are images.
    pub images: bool,
    /// The given skills.
    pub skills: Vec<String>,
    /// The rows, in file order.
    pub rows: Vec<Transition>,
}

/// What is wrong with a transitions file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DatasetErrorKind {
    /// A file could not be read.
    #[error("cannot read: {0}")]
    Io(String),
    /// The file is not UTF-8 (the byte offset of the first bad byte).
    #[error("file is not valid UTF-8 (first bad byte at offset {0})")]
    NotUtf8(usize),
    /// The file is empty.
    #[error("missing header (expected `episode,step,pre_...,skill,post_...,executable`)")]
    MissingHeader,
    /// The header is not of the expected shape.
    #[error("bad header: {0}")]
    BadHeader(String),
    /// A row has the wrong number of cells.
    #[error("wrong number of columns: expected {expected}, found {found}")]
    ColumnCount {
        /// Cells the header has.
        expected: usize,
        /// Cells the row has.
        found: usize,
    },
    /// A state value is not a finite number.
    #[error("not a finite number: `{0}`")]
    NotNumeric(String),
    /// An episode or step is not a non-negative integer.
    #[error("not a non-negative integer: `{0}`")]
    NotInteger(String),
    /// A skill that `skills.txt` does not list.
    #[error("unknown skill `{0}`")]
    UnknownSkill(String),
    /// A referenced image file does not exist.
    #[error("image file missing: {0}")]
    MissingImage(String),
    /// A referenced image file is not a PNG.
    #[error("not a usable image: {0}: {1}")]
    NotPng(String, String),
    /// An image name that is absolute or climbs out of the dataset's folder.
    #[error("image path `{0}` leaves the dataset's folder")]
    ImageOutside(String),
}

/// An error at a place in a file (line and column 1-based; 0 when not about a cell).
#[derive(Clone, Debug, PartialEq)]
pub struct DatasetError {
    /// The file.
    pub file: String,
    /// Line.
    pub line: usize,
    /// Column (characters, of the cell's start).
    pub col: usize,
    /// What is wrong.
    pub kind: DatasetErrorKind,
}

impl fmt::Display for DatasetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "{}:{}:{}: {}", self.file, self.line, self.col, self.kind)
        } else {
            write!(f, "{}: {}", self.file, self.kind)
        }
    }
}

impl std::error::Error for DatasetError {}

fn read_text(path: &Path) -> Result<String, DatasetError> {
    let err = |m: String| DatasetError {
        file: path.display().to_string(),
        line: 0,
        col: 0,
        kind: DatasetErrorKind::Io(m),
    };
    let meta = std::fs::metadata(path).map_err(|e| err(e.to_string()))?;
    if meta.len() > MAX_CSV_BYTES {
        return Err(err(format!(
            "{} bytes is more than the {MAX_CSV_BYTES} a transitions file may have",
            meta.len()
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| err(e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| {
        // Name the line and column of the first bad byte, as the spec readers do.
        let at = e.utf8_error().valid_up_to();
        let before = &e.as_bytes()[..at];
        let line = before.iter().filter(|&&c| c == b'\n').count() + 1;
        let start = before
            .iter()
            .rposition(|&c| c == b'\n')
            .map_or(0, |p| p + 1);
        let col = String::from_utf8_lossy(&before[start..]).chars().count() + 1;
        DatasetError {
            file: path.display().to_string(),
            line,
            col,
            kind: DatasetErrorKind::NotUtf8(at),
        }
    })
}

/// Reads `path`, with the given skills from `skills.txt` in the same folder.
pub fn read_transitions(path: &Path) -> Result<Transitions, DatasetError> {
    let list = path.with_file_name("skills.txt");
    let skills: Vec<String> = read_text(&list)?
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(String::from)
        .collect();
    read_transitions_with(path, &skills)
}

/// Reads `path` with the given skill names.
pub fn read_transitions_with(path: &Path, skills: &[String]) -> Result<Transitions, DatasetError> {
    let text = read_text(path)?;
    let file = path.display().to_string();
    let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
    parse(&text, &file, &dir, skills)
}

/// The cells of a line with their 1-based character columns.
fn cells(line: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut col = 1;
    for c in line.split(',') {
        out.push((col, c));
        col += c.chars().count() + 1;
    }
    out
}

/// Parses CSV text (`file` names it in errors; image paths are relative to `dir`).
pub fn parse(
    text: &str,
    file: &str,
    dir: &Path,
    skills: &[String],
) -> Result<Transitions, DatasetError> {
    let mut lines = text.lines().enumerate();
    let Some((_, header)) = lines.next().filter(|(_, l)| !l.trim().is_empty()) else {
        return Err(error_at(file, 1, 1, DatasetErrorKind::MissingHeader));
    };
    let reader = RowReader {
        file,
        dir,
        skills,
        layout: layout(header.trim_end_matches('\r'), file)?,
    };
    let mut rows = Vec::new();
    for (i, raw) in lines {
        let raw = raw.trim_end_matches('\r');
        if raw.trim().is_empty() {
            continue;
        }
        rows.push(reader.row(i + 1, raw)?);
    }
    Ok(Transitions {
        state_variables: reader.layout.state_variables,
        images: reader.layout.images,
        skills: skills.to_vec(),
        rows,
    })
}

/// An error at `line` and `col` of `file`.
fn error_at(file: &str, line: usize, col: usize, kind: DatasetErrorKind) -> DatasetError {
    DatasetError {
        file: file.to_string(),
        line,
        col,
        kind,
    }
}

/// The shape of the rows, as the header gives it.
struct Layout {
    /// The state variables, from the `pre_` columns.
    state_variables: Vec<String>,
    /// The index of the `skill` column.
    skill_col: usize,
    /// How many cells a row has.
    width: usize,
    /// Whether the readings are images.
    images: bool,
}

/// Reads the header, line 1 of `file`: `episode,step,pre_...,skill,post_...,executable`.
fn layout(header: &str, file: &str) -> Result<Layout, DatasetError> {
    let head = cells(header);
    let names: Vec<&str> = head.iter().map(|c| c.1).collect();
    let bad = |col: usize, m: String| error_at(file, 1, col, DatasetErrorKind::BadHeader(m));
    check_leading_columns(&head, file)?;
    let Some(skill_col) = names.iter().position(|&n| n == "skill") else {
        return Err(bad(1, "no `skill` column".into()));
    };
    let pre: Vec<String> = names[2..skill_col]
        .iter()
        .enumerate()
        .map(|(i, n)| {
            n.strip_prefix("pre_")
                .map(String::from)
                .ok_or_else(|| bad(head[i + 2].0, format!("`{n}` should be `pre_<variable>`")))
        })
        .collect::<Result<_, _>>()?;
    let want = 2 * pre.len() + 4;
    if names.len() != want || names[want - 1] != "executable" {
        return Err(bad(
            1,
            format!(
                "expected {} pre columns, `skill`, as many post columns and `executable`",
                pre.len()
            ),
        ));
    }
    for (i, v) in pre.iter().enumerate() {
        let c = skill_col + 1 + i;
        if names[c] != format!("post_{v}") {
            return Err(bad(
                head[c].0,
                format!("expected `post_{v}`, found `{}`", names[c]),
            ));
        }
    }
    if pre.is_empty() {
        return Err(bad(1, "no state columns".into()));
    }
    let images = pre == ["image"];
    Ok(Layout {
        state_variables: pre,
        skill_col,
        width: want,
        images,
    })
}

/// Checks that the header `head` (its cells) starts with `episode,step`.
fn check_leading_columns(head: &[(usize, &str)], file: &str) -> Result<(), DatasetError> {
    let first = head.first().map(|c| c.1);
    if first != Some("episode") {
        // A first line of numbers means the header was left out.
        let kind = if first.is_some_and(|n| n.parse::<f64>().is_ok()) {
            DatasetErrorKind::MissingHeader
        } else {
            DatasetErrorKind::BadHeader("the first column must be `episode`".into())
        };
        return Err(error_at(file, 1, 1, kind));
    }
    if head.get(1).map(|c| c.1) != Some("step") {
        let col = head.get(1).map_or(1, |c| c.0);
        let m = "the second column must be `step`".into();
        return Err(error_at(file, 1, col, DatasetErrorKind::BadHeader(m)));
    }
    Ok(())
}

/// What the rows of one file are read against.
struct RowReader<'a> {
    /// The file, for errors.
    file: &'a str,
    /// The folder image paths are relative to.
    dir: &'a Path,
    /// The given skills.
    skills: &'a [String],
    /// The header's shape.
    layout: Layout,
}

impl RowReader<'_> {
    /// An error at `line` and `col` of the file.
    fn at(&self, line: usize, col: usize, kind: DatasetErrorKind) -> DatasetError {
        error_at(self.file, line, col, kind)
    }

    /// The index of the given skill `name`, found at `line` and `col`.
    fn skill_of(&self, line: usize, col: usize, name: &str) -> Result<usize, DatasetError> {
        self.skills
            .iter()
            .position(|s| s == name)
            .ok_or_else(|| self.at(line, col, DatasetErrorKind::UnknownSkill(name.to_string())))
    }

    /// Reads the row `raw` (not blank) at `line`.
    fn row(&self, line: usize, raw: &str) -> Result<Transition, DatasetError> {
        let want = self.layout.width;
        let skill_col = self.layout.skill_col;
        let c = cells(raw);
        if c.len() != want {
            return Err(self.at(
                line,
                1,
                DatasetErrorKind::ColumnCount {
                    expected: want,
                    found: c.len(),
                },
            ));
        }
        let int = |k: usize| -> Result<u64, DatasetError> {
            c[k].1.parse::<u64>().map_err(|_| {
                self.at(
                    line,
                    c[k].0,
                    DatasetErrorKind::NotInteger(c[k].1.to_string()),
                )
            })
        };
        let (ecol, ex) = c[want - 1];
        let mut executable = Vec::new();
        let mut col = ecol;
        if !ex.is_empty() {
            for name in ex.split(';') {
                executable.push(self.skill_of(line, col, name)?);
                col += name.chars().count() + 1;
            }
        }
        Ok(Transition {
            episode: int(0)?,
            step: int(1)?,
            pre: self.reading(line, &c, 2)?,
            skill: self.skill_of(line, c[skill_col].0, c[skill_col].1)?,
            post: self.reading(line, &c, skill_col + 1)?,
            executable,
        })
    }

    /// The reading whose cells start at index `from` of the row `c` at `line`.
    fn reading(
        &self,
        line: usize,
        c: &[(usize, &str)],
        from: usize,
    ) -> Result<Observation, DatasetError> {
        if self.layout.images {
            let (col, name) = c[from];
            return self.image(line, col, name);
        }
        let n = self.layout.state_variables.len();
        let mut x = Vec::with_capacity(n);
        for &(col, v) in &c[from..from + n] {
            match v.parse::<f64>() {
                Ok(f) if f.is_finite() => x.push(f),
                _ => return Err(self.at(line, col, DatasetErrorKind::NotNumeric(v.to_string()))),
            }
        }
        Ok(Observation::State(x))
    }

    /// The image named `name`, in the cell at `line` and `col`, checked to decode.
    fn image(&self, line: usize, col: usize, name: &str) -> Result<Observation, DatasetError> {
        // Images are named relative to the dataset's folder; a name that leaves it
        // (absolute, or through `..`) is refused rather than followed.
        let rel = Path::new(name);
        if rel.is_absolute()
            || rel
                .components()
                .any(|c| !matches!(c, std::path::Component::Normal(_)))
        {
            return Err(self.at(line, col, DatasetErrorKind::ImageOutside(name.to_string())));
        }
        let p = self.dir.join(rel);
        let bytes = std::fs::File::open(&p)
            .and_then(|f| {
                let mut b = Vec::new();
                std::io::Read::read_to_end(
                    &mut std::io::Read::take(f, MAX_IMAGE_BYTES + 1),
                    &mut b,
                )?;
                Ok(b)
            })
            .map_err(|_| {
                self.at(
                    line,
                    col,
                    DatasetErrorKind::MissingImage(p.display().to_string()),
                )
            })?;
        // Decoded in full, so that a truncated or corrupt image is found here, at its
        // row, and not later inside the learner.
        let decoded = if bytes.len() as u64 > MAX_IMAGE_BYTES {
            Err(format!("more than {MAX_IMAGE_BYTES} bytes"))
        } else {
            super::GrayImage::from_png(&bytes).map_err(|e| e.to_string())
        };
        if let Err(why) = decoded {
            return Err(self.at(
                line,
                col,
                DatasetErrorKind::NotPng(p.display().to_string(), why),
            ));
        }
        Ok(Observation::Image(p))
    }
}
