//! SKELETON: being written (issue 4).
