//! hantun's integration tests: one test binary (faster to link), one module per area.

mod it;
