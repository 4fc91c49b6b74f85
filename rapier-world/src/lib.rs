//! rapier2d world (issue 4).
