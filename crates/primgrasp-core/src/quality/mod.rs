//! Grasp quality (in progress)
