//! Errors of the replay buffer and its statistics.

/// Why a replay buffer or its statistics refused an operation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// The capacity was 0 or above `u32::MAX`.
    #[error("invalid capacity {capacity}: it must be between 1 and {}", u32::MAX)]
    InvalidCapacity {
        /// The capacity asked for.
        capacity: usize,
    },
    /// A field had the wrong length.
    #[error("{field} has length {found}, expected {expected}")]
    Dimension {
        /// The field: "observation", "action", "next observation", or a batch field.
        field: &'static str,
        /// The length the buffer was built for.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// The reward was refused (NaN or infinite); nothing was stored.
    #[error("reward refused: {0}")]
    Reward(#[from] rrs_core::Error),
    /// Sampling from an empty buffer.
    #[error("cannot sample from an empty replay buffer")]
    Empty,
}
