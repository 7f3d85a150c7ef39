//! The in-memory case: constants, mk blocks, parameters, motion and domain.
