//! The package's exceptions: `EgoradarError` for a failure, `InputError` (a subclass) for bad
//! input — the cases where the CLI exits 2 — each with the CLI's one-line message.

use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::PyException;

create_exception!(
    egoradar,
    EgoradarError,
    PyException,
    "A failure inside egoradar (I/O, synthesis, a run that could not finish)."
);
create_exception!(
    egoradar,
    InputError,
    EgoradarError,
    "Bad input: a malformed scene, cfg, .bin or argument. The message names the file, line or \
     byte offset and field, as the CLI's does (where the CLI exits with status 2)."
);

/// Bad input, with its one-line message.
pub(crate) fn input(msg: impl std::fmt::Display) -> PyErr {
    InputError::new_err(msg.to_string())
}

/// A failure that is not the input's fault.
pub(crate) fn failure(msg: impl std::fmt::Display) -> PyErr {
    EgoradarError::new_err(msg.to_string())
}
