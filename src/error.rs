//! Errors, split by who must act: the author of an input file ([`InputError`], exit code 2)
//! or the numerics ([`SolveError`], exit code 1).

use std::fmt;

/// A bad input: a model file, a command-line argument, a measured-data file.
///
/// Displayed as one line: `FILE: KEY: REASON` (or `FILE:LINE:COL: REASON` for syntax errors).
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// The file (or `command line`) the bad value came from.
    pub file: String,
    /// The dotted key path (`conductor.tension`, `attachments[1].position`), or
    /// `line:column` for a syntax error, or the option name for a command-line error.
    pub key: String,
    /// What is wrong and, where it helps, what would be right.
    pub reason: String,
}

impl InputError {
    /// Builds an input error from its three parts.
    pub fn new(file: impl Into<String>, key: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            file: file.into(),
            key: key.into(),
            reason: reason.into(),
        }
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // one line, always: newlines inside a reason are flattened
        let reason = self.reason.replace('\n', " ");
        if self.key.is_empty() {
            write!(f, "{}: {}", self.file, reason)
        } else {
            write!(f, "{}: {}: {}", self.file, self.key, reason)
        }
    }
}

impl std::error::Error for InputError {}

/// What kind of failure a [`SolveError`] is, with the data a caller can act on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolveErrorKind {
    /// A banded LDLᵀ met a pivot too small to trust: the matrix is singular to working
    /// precision (at that shift, frequency or time step).
    Breakdown(crate::banded::Breakdown),
    /// An iteration (Newton, Lanczos restarts, mesh refinement) stopped short of its
    /// tolerance.
    NoConvergence,
    /// An eigen-solve returned another number of modes than the Sylvester inertia count
    /// promised, or than the job asked for.
    CountMismatch {
        /// Modes the count promised (or the job asked for).
        expected: usize,
        /// Modes found.
        found: usize,
    },
    /// The job needs a finer mesh than the engine affords.
    Unresolved,
    /// Anything else: a degenerate model (no stiffness, a singular mass), an argument out
    /// of range of a library routine, an internal inconsistency.
    Other,
}

/// A computation that could not deliver a trustworthy answer: a singular matrix, a solver
/// that did not converge, an eigen-solve that returned fewer modes than the inertia count.
///
/// It keeps its [`SolveErrorKind`] from where it arose up to the command line, which prints
/// the one-line [`SolveError::reason`] and exits with code 1.
#[derive(Debug, Clone, PartialEq)]
pub struct SolveError {
    /// What kind of failure.
    pub kind: SolveErrorKind,
    /// What failed and what was tried.
    pub reason: String,
}

impl SolveError {
    /// A failure of kind [`SolveErrorKind::Other`] with a message.
    pub fn new(reason: impl Into<String>) -> Self {
        Self::of(SolveErrorKind::Other, reason)
    }

    /// A failure of the given kind with a message.
    pub fn of(kind: SolveErrorKind, reason: impl Into<String>) -> Self {
        Self {
            kind,
            reason: reason.into(),
        }
    }

    /// A factorisation that broke down at `b`, with a message.
    pub fn breakdown(b: crate::banded::Breakdown, reason: impl Into<String>) -> Self {
        Self::of(SolveErrorKind::Breakdown(b), reason)
    }

    /// An iteration that did not converge, with a message.
    pub fn no_convergence(reason: impl Into<String>) -> Self {
        Self::of(SolveErrorKind::NoConvergence, reason)
    }

    /// `found` modes where `expected` were due, with a message.
    pub fn count_mismatch(expected: usize, found: usize, reason: impl Into<String>) -> Self {
        Self::of(SolveErrorKind::CountMismatch { expected, found }, reason)
    }
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "solve failed: {}", self.reason.replace('\n', " "))
    }
}

impl std::error::Error for SolveError {}

/// Any error a command can end with; its [`Error::exit_code`] is what the CLI returns.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// Bad input (exit code 2).
    Input(InputError),
    /// Failed computation (exit code 1).
    Solve(SolveError),
    /// A result computed but not delivered: standard output could not be written (a full
    /// disk, a file-size limit). Exit code 1, like a failed computation: the input was fine.
    Output(String),
}

impl Error {
    /// Process exit code: 2 for bad input, 1 for a failed computation.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input(_) => 2,
            Error::Solve(_) | Error::Output(_) => 1,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Input(e) => e.fmt(f),
            Error::Solve(e) => e.fmt(f),
            Error::Output(reason) => write!(f, "output failed: {}", reason.replace('\n', " ")),
        }
    }
}

impl std::error::Error for Error {}

impl From<InputError> for Error {
    fn from(e: InputError) -> Self {
        Error::Input(e)
    }
}

impl From<SolveError> for Error {
    fn from(e: SolveError) -> Self {
        Error::Solve(e)
    }
}
