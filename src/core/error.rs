//! The error types of the core: one small enum for curve files, one for images, one for
//! everything else (which holds the other two).
//!
//! Each error is handled exactly once by the caller: the CLI prints it as one line on stderr, the
//! explorer shows it in its status area. The `Display` text is that one line, so it names what is
//! wrong (the file and line, the channel, the valid names) without needing the source chain.

use std::fmt;

/// What is wrong with a curve CSV file (the file and line are in [`CurveFileError`]).
#[derive(Debug, Clone, PartialEq)]
pub enum CsvProblem {
    /// The file has no bytes, or only blank lines.
    Empty,
    /// The header has only a wavelength column: there is no curve to read.
    NoCurveColumns,
    /// Fewer than two data rows: a curve needs at least two samples to be interpolated.
    TooFewRows {
        /// The data rows found.
        rows: usize,
    },
    /// A row has a different number of cells than the header.
    Ragged {
        /// The header's cells.
        expected: usize,
        /// This row's cells.
        found: usize,
    },
    /// A cell is not a number.
    NonNumeric {
        /// The column's header.
        column: String,
        /// The cell as written.
        cell: String,
    },
    /// A cell is NaN or infinite.
    NotFinite {
        /// The column's header.
        column: String,
        /// The cell as written.
        cell: String,
    },
    /// The wavelength cell of a row is empty.
    MissingWavelength,
    /// Wavelengths must increase down the file.
    Unsorted {
        /// The row above's wavelength, nm.
        previous_nm: f64,
        /// This row's wavelength, nm.
        this_nm: f64,
    },
    /// The same wavelength appears twice.
    Duplicate {
        /// The repeated wavelength, nm.
        wavelength_nm: f64,
    },
    /// The file could not be read at all (the OS error text).
    Io(String),
    /// The CSV itself is malformed (e.g. bad quoting or invalid UTF-8).
    Malformed(String),
}

impl fmt::Display for CsvProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CsvProblem::Empty => write!(f, "the file is empty"),
            CsvProblem::NoCurveColumns => {
                write!(
                    f,
                    "the header names a wavelength column but no curve column"
                )
            }
            CsvProblem::TooFewRows { rows } => {
                write!(f, "too few rows: {rows} data row(s), at least 2 are needed")
            }
            CsvProblem::Ragged { expected, found } => write!(
                f,
                "ragged row: {found} cell(s) where the header has {expected}"
            ),
            CsvProblem::NonNumeric { column, cell } => {
                write!(f, "column `{column}`: `{cell}` is not a number")
            }
            CsvProblem::NotFinite { column, cell } => {
                write!(f, "column `{column}`: `{cell}` is not a finite number")
            }
            CsvProblem::MissingWavelength => write!(f, "the wavelength cell is empty"),
            CsvProblem::Unsorted {
                previous_nm,
                this_nm,
            } => write!(
                f,
                "wavelengths are not increasing: {this_nm} nm after {previous_nm} nm"
            ),
            CsvProblem::Duplicate { wavelength_nm } => {
                write!(f, "duplicate wavelength {wavelength_nm} nm")
            }
            CsvProblem::Io(e) => write!(f, "cannot read: {e}"),
            CsvProblem::Malformed(e) => write!(f, "malformed CSV: {e}"),
        }
    }
}

/// A curve file that could not be loaded: which file, which line (1-based, the header is line 1) and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct CurveFileError {
    /// The path or built-in name of the file.
    pub file: String,
    /// The 1-based line, where the problem is on one line.
    pub line: Option<u64>,
    /// What is wrong.
    pub problem: CsvProblem,
}

impl fmt::Display for CurveFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}: line {}: {}", self.file, line, self.problem),
            None => write!(f, "{}: {}", self.file, self.problem),
        }
    }
}

/// Why an image could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImageError {
    /// The file could not be opened or decoded.
    #[error("{file}: cannot read the image: {why}")]
    Unreadable {
        /// The path as given.
        file: String,
        /// What the decoder said.
        why: String,
    },
    /// The image has no pixels.
    #[error("{file}: the image is {width}×{height}: it has no pixels")]
    Empty {
        /// The path as given.
        file: String,
        /// The width the file states.
        width: u32,
        /// The height the file states.
        height: u32,
    },
}

/// Every other way a request to the core can be wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A curve file could not be loaded.
    #[error(transparent)]
    CurveFile(#[from] CurveFileError),
    /// A built-in name that does not exist; `valid` lists the ones that do.
    #[error("unknown {kind} `{name}`; valid: {valid}")]
    UnknownName {
        /// What was named (`response`, `basis`, `solver`, …).
        kind: &'static str,
        /// The name given.
        name: String,
        /// The valid names, comma-separated.
        valid: String,
    },
    /// A target component that is NaN or infinite.
    #[error("target channel {channel} is {value}: every component must be a finite number")]
    NonFiniteTarget {
        /// The channel, from 0.
        channel: usize,
        /// The value given.
        value: f64,
    },
    /// A tolerance that is not a finite number > 0.
    #[error("{name} must be a finite number > 0, got {value}")]
    BadTolerance {
        /// The tolerance's name.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// ∫Base_c·c dλ = 0: the correction k = diff / ∫Base_c·c is undefined for this channel.
    #[error("basis function {channel} (`{label}`) is {why} to its channel's response curve (∫Base·c dλ = {integral:e}): k is undefined")]
    DegenerateBasis {
        /// The channel, from 0.
        channel: usize,
        /// The basis function's name.
        label: String,
        /// How it fails (`orthogonal`, …).
        why: &'static str,
        /// ∫Base_c·c dλ.
        integral: f64,
    },
    /// Two basis functions are (numerically) the same direction, so the cycle cannot separate their channels.
    #[error("basis functions {a} (`{label_a}`) and {b} (`{label_b}`) are collinear")]
    CollinearBasis {
        /// The first function's index.
        a: usize,
        /// The second function's index.
        b: usize,
        /// The first function's name.
        label_a: String,
        /// The second function's name.
        label_b: String,
    },
    /// The N×N matrix ⟨c_i, Base_j⟩ is singular: some colours cannot be reached by any combination of the basis.
    #[error("the basis spans too few colours: the matrix of ∫c_i·Base_j dλ is singular (condition {condition:e})")]
    SingularBasis {
        /// The matrix's condition number.
        condition: f64,
    },
    /// Two inputs that must agree in size do not.
    #[error("{what}: expected {expected}, found {found}")]
    Mismatch {
        /// What was counted.
        what: String,
        /// How many were needed.
        expected: usize,
        /// How many were given.
        found: usize,
    },
    /// A wavelength grid that is not uniform, finite and at least two samples long.
    #[error("bad wavelength grid: {0}")]
    BadGrid(String),
    /// A constraint spelled wrong or with parameters out of range.
    #[error("bad constraint `{spec}`: {why}")]
    BadConstraint {
        /// The constraint as written.
        spec: String,
        /// What is wrong with it.
        why: String,
    },
    /// A target so large that its spectrum overflows f64 even after the solver's internal scaling.
    #[error("a target of magnitude {magnitude:e} gives a spectrum beyond the range of 64-bit floats: scale the target down")]
    Unrepresentable {
        /// The largest |component| of the target.
        magnitude: f64,
    },

    /// Any other argument out of its range.
    #[error("{0}")]
    BadArgument(String),
    /// Long work stopped because its caller cancelled it.
    #[error("cancelled")]
    Cancelled,
    /// An output file could not be created, written or put in place (the OS error text, or what
    /// the file's encoder refused); `file` is the path the user asked for, not a temporary.
    #[error("{file}: cannot write: {why}")]
    Write {
        /// The path asked for.
        file: String,
        /// The OS error text, or what the encoder refused.
        why: String,
    },
    /// An input file could not be read (the OS error text); `file` is the path as given.
    #[error("{file}: cannot read: {why}")]
    Read {
        /// The path as given.
        file: String,
        /// The OS error text.
        why: String,
    },
    /// An image could not be opened or decoded, or has no pixels.
    #[error(transparent)]
    Image(#[from] ImageError),
}

impl Error {
    /// A read failure, as one line naming the file.
    pub fn read(file: &std::path::Path, why: impl fmt::Display) -> Self {
        Error::Read {
            file: file.display().to_string(),
            why: why.to_string(),
        }
    }
}

/// The core's result type.
pub type Result<T> = std::result::Result<T, Error>;
