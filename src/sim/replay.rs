//! Replay (todo)
