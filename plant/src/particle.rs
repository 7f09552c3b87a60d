//! SKELETON: the particle models (2.1) and (2.5) are being written (issue 2).
