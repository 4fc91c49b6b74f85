//! The check of a scenario table's numbers (`[avoidance]`, `[navigation]`) and its error.

/// A value of the scenario table `[section]` out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("[{section}] {name} = {value} is out of range: {expected}")]
pub struct OutOfRange {
    /// The table (`avoidance`, `navigation`).
    pub section: &'static str,
    /// The key.
    pub name: &'static str,
    /// The rejected value, as text.
    pub value: String,
    /// What is accepted.
    pub expected: &'static str,
}

/// `Ok` when `value` is finite and `ok` holds, else the [`OutOfRange`] error of
/// `[section] name`.
pub fn check_range(
    section: &'static str,
    name: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), OutOfRange> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(OutOfRange {
            section,
            name,
            value: value.to_string(),
            expected,
        })
    }
}
