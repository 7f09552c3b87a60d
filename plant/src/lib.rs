//! The submarine plant.
