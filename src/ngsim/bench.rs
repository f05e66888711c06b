//! Parser throughput benchmark (rerun it; figures come from here, not from timed tests).
