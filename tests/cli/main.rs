//! End-to-end tests of the `illum` binary (declared as the `cli` test of the `illum` package so
//! that cargo builds the binary and sets `CARGO_BIN_EXE_illum`; see tests/README.md).

mod bad_inputs;
mod render;
mod support;
