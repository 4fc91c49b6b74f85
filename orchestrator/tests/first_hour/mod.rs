//! A new user's first hour: the smallest scenario that runs, the "Write your own world" steps of
//! README.md, `fopid check` and its defaults table, and what `fopid tune` tells before and
//! while it works.
mod check;
mod minimal;
mod readme;
mod tune_progress;
