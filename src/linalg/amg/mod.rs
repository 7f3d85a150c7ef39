//! placeholder
#[derive(Debug, Clone, Default)]
pub struct AmgOptions;
pub struct AmgPreconditioner;
pub enum Smoother {}
