//! Studies over the robot loop: [`tuning`] (PSO over the gains with a robot objective,
//! checkpoints, typed summary; paper eq. 23–28, Table 1), [`reproduction`] (the paper's
//! experiments and their report, the study under motor limits), [`loop_robustness`] (stability
//! margins, Monte-Carlo over the robot's parameters) and [`navbench`] (generated benchmark
//! worlds for the navigator).
#![deny(unsafe_code)]
pub mod loop_robustness;
pub mod navbench;
pub mod reproduction;
pub mod tuning;
