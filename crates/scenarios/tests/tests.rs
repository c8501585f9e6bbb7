//! The `scenarios` integration tests: the paper's closed-loop results (SPEC §4 self-check,
//! Figs. 10, 11, 13), model uncertainty, integration convergence and the command line.
