//! Synthetic human motions on the generated human model, written as MVNX v4.
