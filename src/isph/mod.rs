//! The incompressible projection step (spec/isph.md §4).
